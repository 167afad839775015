// Relighting of baked SH coefficients (thesis shRelight.sl and shOcclusion,
// eq. 3.20): per point a dot product of its coefficients with the light's.
//
// Lights (several are summed):
//   dir:x,y,z[:intensity]   a distant light; (x,y,z) points from the surface
//                           towards the light (RSL's L). Gives the float
//                           channel `unoccluded` = intensity * sum_i c_i Y_i(l)
//                           (with visibility transfer: the visibility at l;
//                           with diffuse transfer: V(l) max(n.l, 0)).
//   sh:coeffs.json[:degrees] RGB SH coefficients of a light in the map frame,
//                           as shenv writes them ({"bands":B,"coefficients":
//                           [[r,g,b],...]}); same channel and meaning as env.
//   env:map.exr[:degrees]   a lat-long HDR map (shadeops/sh/envmap.h, z-up,
//                           thesis or blender layout as shenv --layout),
//                           turned about its up axis by `degrees`. Gives the
//                           colour channel `irradiance` = sum_i c_i L_i (with
//                           diffuse transfer: the shadowed irradiance E; with
//                           visibility transfer: the unweighted visible light).
// Hybrid (issue 14): an env: light with traceSun has its dominant light
// split off (pipeline/dominantlight.h): the rest of the map goes through SH,
// the sun becomes a traced light, which TraceLights adds to `irradiance` with
// a shadow ray per point against the scene's occluders. A window (Hanning,
// Lanczos) damps the ringing of the environment's truncated expansion.
// The light is first taken from world space into the frame of the baked
// coefficients (bake.h): the cloud's world2eye (as shRelight.sl's
// vtransform(bakeCam, L)) or world. Maps are z-up; `mapUp` = y rotates them
// for y-up scenes (map +z -> world +y).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "shadeops/sh/envmap.h"
#include "pipeline/bake.h"
#include "raytrace/scene.h"
#include "util/error.h"
#include "util/math.h"

namespace shl {

struct LightSpec {
  enum class Kind { Directional, Environment, Coefficients } kind = Kind::Directional;
  Vec3 direction{0, 0, 1};  // Directional: towards the light, world space
  float intensity = 1;
  std::string path;         // Environment, Coefficients
  float rotationDegrees = 0;
  bool traceSun = false;  // Environment: split the sun off and ray trace it
  double sunConeDegrees = 3.0;  // kDefaultSunConeDegrees
  // traceSun: split only a sun holding at least this share of the map's
  // light (DominantLight::share; kDominantLightShare for shpass' "auto");
  // below it the whole map goes through SH and nothing is traced.
  double sunMinShare = 0;
};

// Parses one --light argument; errors are one line naming the argument.
Expected<LightSpec> ParseLight(const std::string& text);

enum class MapUp { Z, Y };

// The summed lights, ready to be dotted with a point's coefficients.
struct RelightBasis {
  int bands = 0;
  bool hasDirectional = false;
  bool hasEnvironment = false;
  std::vector<float> directional;  // sum_j I_j Y_i(l_j) in the bake frame
  std::vector<Vec3> environment;   // sum of maps' RGB coefficients in the bake frame
  // --- quality: lights ray traced per point instead of projected to SH.
  struct TracedLight {
    Vec3 direction{0, 0, 1};  // world space, towards the light, unit
    Vec3 intensity{0.0f};     // RGB irradiance at normal incidence
    // World directions over the light's extent sharing the intensity
    // equally (one shadow ray each); empty: `direction` alone.
    std::vector<Vec3> samples;
  };
  std::vector<TracedLight> traced;
  // Per env: light with traceSun, in order: its brightest cone's share of
  // the map's light, whether it was split off or (below sunMinShare) not.
  std::vector<double> sunShares;
};

// worldToFrame: the 3x3 part of world2eye (Eye frame) or identity. layout
// says how env: maps' texels map to directions (as shenv --layout).
Expected<RelightBasis> MakeRelightBasis(const std::vector<LightSpec>& lights, int bands, const Mat3& worldToFrame,
                                        MapUp mapUp, LatLongLayout layout = LatLongLayout::Thesis,
                                        ShWindow window = ShWindow::None);

// Reads shenv's JSON ({"bands":B,"coefficients":[[r,g,b],...]}); errors name
// the file and byte offset.
Expected<ShRgb> ReadShJson(const std::string& path);

// Re-expresses RGB SH coefficients given in world space in another frame:
// g(w) = f(normalize(frameToWorld w)) projected by exact quadrature (exact
// for rotations and reflections, such as RenderMan's left-handed cameras).
Expected<std::vector<Vec3>> ReprojectRgb(int bands, const std::vector<Vec3>& world, const Mat3& frameToWorld);

// Relights n points: coefficients point-major (bands^2 per point);
// unoccluded[n] and irradiance[n] are written when the basis has that kind.
// Sums are taken in double; a result beyond the float range fails, naming
// the first such point.
Status Relight(const RelightBasis& basis, const float* coefficients, size_t n, float* unoccluded,
               Vec3* irradiance);

// Adds the basis' traced lights to irradiance[n]: intensity * V(l), times
// max(n.l, 0) for diffuse transfer, averaged over the light's samples (as a diffuse-transfer bake's SH part is
// the shadowed irradiance). V is one occlusion ray from the point along l,
// starting at the point's radius (the bake's default bias). Thread and order
// independent; the scene must be committed.
Status TraceLights(const RelightBasis& basis, const Scene& occluders, std::span<const Vec3> positions,
                   std::span<const Vec3> normals, std::span<const float> radii, bool diffuse, Vec3* irradiance);

}  // namespace shl
