// Coarser dicing for blurred primitives: GeometricApproximation
// "motionfactor" and "focusfactor" (the names PRMan and Aqsis use). A
// primitive smeared over many pixels by its motion, or out of focus, shows
// none of the detail of micropolygons a pixel wide, yet each of its
// micropolygons costs the hider every sample its blur reaches. Its
// ShadingRate is multiplied by
//   motion: max(1, 0.0833 * motionfactor * travel), travel the pixels its
//     bound's corners move at least over the shutter (from the slowest
//     corner in the slowest motion segment);
//   focus: max(1, 0.025 * focusfactor * coc^2), coc the least radius in
//     pixels of its circle of confusion over its depth (0 when the bound
//     holds the focal plane);
// Aqsis' rule and constants, so that a scene dices as there when the
// factors are 1 (the default, as in Aqsis; 0 turns a factor off).
#pragma once

#include <memory>
#include <span>

#include "renderer/reyes/options.h"
#include "renderer/reyes/primitive.h"

namespace shl::reyes {

// The factor for primitive p (a frame primitive, whose camera-space bound
// over its motion and displacement is `bound`): 1 when neither factor is
// on, nothing blurs, or the bound reaches behind the eye.
float BlurShadingRateScale(const Options& o, const Camera& cam, const Primitive& p, const Box& bound);

// Primitives that fix one dicing rate together (the faces of a subdivision
// mesh, Primitive::RateGroup) all take the least scale among them, before
// any of them fixes the rate: otherwise the rate would follow whichever
// face came first, which depends on the threads.
void UnifyRateGroupScales(std::span<const std::unique_ptr<Primitive>> prims);

}  // namespace shl::reyes
