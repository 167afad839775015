// Geometry "teapot": Newell's Utah teapot (1975) as data, the 32 bicubic
// Bezier patches RenderMan renderers draw for it, in its usual RenderMan
// placement: z up, the bottom on z = 0, the spout along +x, the handle
// along -x, the lid's knob at z = 3.15.
#pragma once

#include <array>

namespace shl::reyes {

inline constexpr int kTeapotPatchCount = 32;
inline constexpr int kTeapotPointCount = 306;

// The control points (x, y, z) of the whole teapot.
extern const std::array<std::array<float, 3>, kTeapotPointCount> kTeapotPoints;

// Each patch's 16 control points as indices into kTeapotPoints, in the
// order Patch "bicubic" "P" takes them (u varies fastest), to be read with
// the Bezier basis in u and v. Rim, body and bottom (4 patches each around
// the axis), handle and spout (4 each), lid (8): neighbouring patches share
// their edge points.
extern const std::array<std::array<int, 16>, kTeapotPatchCount> kTeapotPatches;

}  // namespace shl::reyes
