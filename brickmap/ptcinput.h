// Reading point clouds (.ptc, through the ptc module) as brick map input.
#pragma once

#include <string>

#include "brickmap/brickmap.h"

namespace shl {

// Streams a .ptc file into a PointSet (name = path). Errors name the file
// and byte position, as the ptc reader reports them.
[[nodiscard]] Expected<PointSet> LoadPointSet(const std::string& path);

}  // namespace shl
