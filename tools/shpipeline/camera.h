// The bake camera of a point cloud (thesis fig. 4.2): a RenderMan-style
// perspective camera whose world2eye / world2ndc / format go into the .ptc
// header, and frustum culling against it.
//
// Conventions (RenderMan): camera space is left-handed, +x right, +y up, +z
// forward (the viewing direction). The field of view spans the shorter image
// side. NDC has (0,0) at the top-left of the image and (1,1) at the
// bottom-right; its z is 0 at the near and 1 at the far clipping plane.
// Matrices are stored row-major for the row-vector convention p' = p * M, as
// in the .ptc header; glm::make_mat4 of that storage is the column-vector M.
#pragma once

#include <array>
#include <string>

#include "util/error.h"
#include "util/math.h"

namespace shl {

struct BakeCamera {
  Vec3 from{0, 0, 0};
  Vec3 at{0, 0, 1};
  Vec3 up{0, 1, 0};
  float fovDegrees = 45;
  int width = 640;
  int height = 480;
  float pixelAspect = 1;
  float nearClip = 0.01f;
  float farClip = 1e5f;

  // Rejects coincident from/at, up parallel to the view, fov outside (0,180),
  // a non-positive resolution, bad clipping planes.
  Status Validate() const;
  Mat4 WorldToEye() const;   // column-vector (glm) form
  Mat4 EyeToNdc() const;
  Mat4 WorldToNdc() const { return EyeToNdc() * WorldToEye(); }
  // True when p projects inside the image (widened by margin in NDC units on
  // every side) and lies between the clipping planes.
  bool Sees(const Vec3& p, float margin = 0) const;
};

// The .ptc header's storage of a column-vector matrix (row-major, row vectors).
std::array<float, 16> ToPtcMatrix(const Mat4& m);
Mat4 FromPtcMatrix(const std::array<float, 16>& m);

// "x,y,z" -> vector; "WxH" -> resolution. what names the option in errors.
Expected<Vec3> ParseVec3(const std::string& text, const std::string& what);
Expected<std::array<int, 2>> ParseResolution(const std::string& text, const std::string& what);

}  // namespace shl
