// The camera of a point cloud (world2eye, world2ndc, format) in RenderMan's
// conventions: eye space is left-handed (+x right, +y up, +z forward), NDC
// has (0, 0) at the top-left of the image and (1, 1) at the bottom-right,
// raster = NDC * resolution. The 16-float arrays of a PtcHeader are row-major
// for row vectors (p' = p * M), which is exactly glm's column-major storage
// of the same transform for column vectors.
#pragma once

#include "ptc/ptcfile.h"
#include "util/math.h"

namespace shl {

// The field of view (degrees, on the shorter side) every tool with a look-at
// camera defaults to: meshtoptc, shref, ptcview, bkmview and shpass. 40, the
// examples' camera (examples/bunny/camera.rib) and what the scripts and docs
// pass explicitly, so a command that leaves --fov out sees what they show;
// meshtoptc and shref defaulted to 45 before.
inline constexpr double kDefaultFovDegrees = 40;

struct PtcCamera {
  DMat4 worldToEye{1.0};
  DMat4 worldToNdc{1.0};
  int width = 0;
  int height = 0;

  // From a header's matrices and format (the resolution may be overridden).
  // Fails when world2eye is singular.
  static Expected<PtcCamera> FromHeader(const PtcHeader& header, int width = 0, int height = 0);
  // A perspective look-at camera as RenderMan's Projection "perspective"
  // builds it: fov applies to the shorter image side, near/far map to NDC z 0/1.
  static PtcCamera LookAt(const DVec3& from, const DVec3& to, const DVec3& up, double fovDegrees, int width,
                          int height, double nearClip = 0.01, double farClip = 1e5);
  // Writes world2eye, world2ndc and format into a header.
  void ToHeader(PtcHeader& header) const;

  // True when a world point projects inside the image widened by margin
  // (NDC units) on every side and lies between the clipping planes (NDC z in
  // [0, 1]); the frustum culling of a bake camera (thesis fig. 4.2).
  bool Sees(const DVec3& world, double margin = 0) const;
  // Raster position (x, y in pixels) and eye-space depth z of a world point;
  // false when it is not in front of the camera.
  bool Project(const DVec3& world, DVec3& raster) const;
  // The world-space ray through raster point (x, y): origin on the eye plane
  // (the eye itself for perspective) and unit direction. False if the
  // matrices cannot map that pixel back.
  bool Ray(double x, double y, DVec3& origin, DVec3& direction) const;
};

}  // namespace shl
