// A structural check of PLY bytes before they go to Assimp, whose PLY
// importer (Debian's 5.2) crashes on malformed headers and bodies (found by
// tests/fuzz/mesh). Not a second parser: it only walks the header grammar
// and the body's item sizes, and checks that face indices are in range.
#pragma once

#include <string>
#include <string_view>

#include "util/error.h"

namespace shl {

// One-line errors "path: line N: problem" (header) or "path: byte N:
// problem" (binary body) / "path: element E item I: problem".
Status CheckPly(std::string_view bytes, const std::string& path);

}  // namespace shl
