// The bake camera of a point cloud (thesis fig. 4.2): the look-at
// parameters meshtoptc takes, checked, and turned into a PtcCamera (whose
// LookAt holds the one implementation of the RenderMan camera math:
// left-handed eye space, fov on the shorter side, NDC (0,0) top-left), plus
// the .ptc matrix storage and the option parsers the tools share.
#pragma once

#include <array>
#include <string>

#include "ptc/ptccamera.h"
#include "util/error.h"
#include "util/math.h"

namespace shl {

struct BakeCamera {
  Vec3 from{0, 0, 0};
  Vec3 at{0, 0, 1};
  Vec3 up{0, 1, 0};
  float fovDegrees = float(kDefaultFovDegrees);
  int width = 640;
  int height = 480;
  float nearClip = 0.01f;
  float farClip = 1e5f;

  // Rejects coincident from/at, up parallel to the view, fov outside (0,180),
  // a non-positive resolution, bad clipping planes.
  Status Validate() const;
  // PtcCamera::LookAt of these parameters (call after Validate).
  PtcCamera Camera() const;
};

// The .ptc header's storage of a column-vector matrix (row-major, row vectors).
std::array<float, 16> ToPtcMatrix(const Mat4& m);
Mat4 FromPtcMatrix(const std::array<float, 16>& m);

// "x,y,z" -> vector; "WxH" -> resolution. what names the option in errors.
Expected<Vec3> ParseVec3(const std::string& text, const std::string& what);
Expected<std::array<int, 2>> ParseResolution(const std::string& text, const std::string& what);

}  // namespace shl
