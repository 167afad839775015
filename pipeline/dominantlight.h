// The dominant light of a lat-long environment map, split off for the hybrid
// of issue 14: a small, very bright sun cannot be represented by a few SH
// bands (at 16 coefficients its cast shadow is lost and the truncation rings
// as a tint under objects), but as a distant light it costs one shadow ray a
// point. SplitDominantLight takes the sun out of the map, leaving a smooth
// sky for SH, and returns it as a distant light of the same energy:
//   - the sun's centre is the brightest texel (luminance);
//   - the sun region is the cone of `coneDegrees` about it;
//   - the sky under the sun ("fill", per channel) is the median of the ring
//     between one and two cone radii, so the glow around the sun stays sky;
//   - each texel of the cone gives its excess over the fill, (L - fill) dOmega,
//     to the light and is set to the fill. The light's intensity is the
//     summed excess (the irradiance it gives a surface facing it) and its
//     direction the excess-weighted mean direction of the cone's texels;
//   - its share is that excess's part of the whole map's light (luminance
//     times solid angle over the sphere), which says whether the map has a
//     dominant light at all (a sun holds half of a clear sky's light; an
//     overcast sky or a courtyard's brightest patch a few percent).
// SH(sky) + intensity * Y(direction) is the projection of the whole map up
// to the sun's extent (tests check it), so nothing is lost or counted twice.
#pragma once

#include <string>
#include <vector>

#include "shadeops/sh/envmap.h"
#include "util/error.h"
#include "util/imageio.h"
#include "util/math.h"

namespace shl {

struct DominantLight {
  DVec3 direction{0, 0, 1};  // map space (z up), unit, towards the light
  Vec3 intensity{0.0f};      // RGB irradiance at normal incidence
  Vec3 fill{0.0f};           // the sky radiance left in the cone
  int texels = 0;            // texels of the cone
  double share = 0;          // excess luminance / the map's luminance, both times solid angle
  // Directions (map space) over the sun's extent, each carrying an equal
  // share of the intensity: texel centres drawn by stratified inversion of
  // the cone's positive excess luminance, so the traced sun's penumbra has
  // the map's sun size instead of a point light's hard edge.
  std::vector<DVec3> samples;
};

inline constexpr int kSunSamples = 16;

inline constexpr double kDefaultSunConeDegrees = 3.0;

// The share from which a map's brightest cone counts as its dominant light
// (shpass' trace_sun = "auto", the default): then tracing it pays for its
// shadow rays (the final pass' CPU time about six times the SH-only one).
// On Blender's maps (docs/shpass.md, the bunny against a path-traced
// reference): sunrise's sun holds 0.60 of its light and split off takes
// the error from 15.7% to 4.6%; forest's 0.073, from 5.1% to 4.8%, over
// and under the 5% goal; sunset's 0.024 gains 0.4 points on 4.2% (not
// worth the rays); courtyard's brightest cone holds 0.003 and splitting it
// changes nothing.
inline constexpr double kDominantLightShare = 0.05;

// `map` is changed in place (the cone set to the fill). Fails, naming
// `name`, for maps that are not 2:1, hold non-finite texels, have no light,
// or for a cone outside (0, 45] degrees.
Expected<DominantLight> SplitDominantLight(Image& map, LatLongLayout layout, double coneDegrees,
                                           const std::string& name);

}  // namespace shl
