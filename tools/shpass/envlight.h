// The SH light sources of a pass file (light type "latlong" or "sh"): what
// their jobs need from the map or coefficient file, computed once when the
// pass file is read so that a bad map is an error before anything runs.
//   - BakeSHLighting dots each point's 16 coefficients with the light's 16
//     RGB coefficients, expressed in the frame of the bake (the scene
//     camera's world -> camera, where shBake.sl's gather directions live);
//   - with trace_sun, the map's sun is first split off (pipeline/
//     dominantlight.h): the coefficients are the rest of the sky's, and the
//     final pass draws the sun as distant lights with ray-traced shadows, one
//     per distinct direction of its samples over the sun's extent, each
//     carrying its samples' equal shares;
//     trace_sun = "auto" (the default) does so only when that sun holds
//     kDominantLightShare of the map's light, else the whole map is SH.
// The same computation as shrelight's (pipeline/relight.h MakeRelightBasis),
// so the renderer path and the point-cloud tool agree.
#pragma once

#include <vector>

#include "tools/shpass/passfile.h"
#include "util/error.h"
#include "util/math.h"

namespace shl::shpass {

// Bands of the SH bake (shBake.sl bakes coeff_00 .. coeff_15).
inline constexpr int kBakeBands = 4;

struct EnvironmentLighting {
  std::vector<Vec3> coefficients;  // kBakeBands^2 RGB, bake frame
  struct SunSample {
    Vec3 towards{0, 0, 1};  // world space, unit, from the surface towards the sun
    Vec3 irradiance{0.0f};  // RGB irradiance at normal incidence of this share
  };
  std::vector<SunSample> sun;  // empty unless trace_sun (or "auto" and the map has a dominant sun)
  double sunShare = -1;        // latlong, trace_sun not false: the brightest cone's share of the map's light
};

// `light` must be an SH source of `file` (its camera is the bake frame).
// Errors name the map or coefficient file.
Expected<EnvironmentLighting> LightFromEnvironment(const PassFile& file, const Light& light);

}  // namespace shl::shpass
