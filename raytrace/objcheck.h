// A check of the numbers of an OBJ's vertex lines before they go to
// tinyobjloader, which reads a number it cannot parse ("nan", "inf", "abc")
// as 0 and a float overflow as inf, so a bad vertex silently moves to the
// origin or its triangle drops out. Not a second parser: it only looks at
// the `v`, `vn` and `vt` lines.
#pragma once

#include <string>
#include <string_view>

#include "util/error.h"

namespace shl {

// One-line errors "path:line: problem": a token that is not a number, a
// value that is not finite or beyond the float range, too few coordinates.
Status CheckObjNumbers(std::string_view bytes, const std::string& path);

}  // namespace shl
