// The output variables displays ask for, copied off a shaded grid: the
// surface shader's variable of that name (an output parameter, or any
// parameter or global it has), else the grid's own global or primitive
// variable, else 0.
#pragma once

#include "renderer/reyes/channels.h"
#include "renderer/reyes/grid.h"
#include "renderer/sl/vm.h"

namespace shl::reyes {

// Fills grid.aov (layout.comps floats per point) from the run shader sh.
void StoreOutputVariables(const sl::Shader& sh, const AovLayout& layout, Grid& grid);

}  // namespace shl::reyes
