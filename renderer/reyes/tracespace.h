// The space the frame's ray scene is built and traced in: camera space
// turned to the axes of world space. Shaders trace in camera space, but a
// camera looking down at a floor sees it slanted, and Embree's axis-aligned
// boxes around slanted triangles are far larger than the triangles (a
// ground of two triangles gets a box around the whole scene): with the
// bench-gather scene, a camera tilted by 30 degrees made every occlusion
// ray cost 1.5 times what the same rays cost in world space (shbake).
// Modellers align geometry with the world's axes, so the scene is rotated
// by the rotation part of world-from-camera (no translation or scale, so
// ray parameters t, lengths and biases are those of camera space; a
// reflection is turned into a rotation by flipping the z axis, which keeps
// the world's axes and every winding). Rays are rotated on the way in, and
// hit normals back; origins and directions the callers hold stay in camera
// space. With an unrotated camera nothing is copied.
#pragma once

#include <span>

#include "raytrace/mesh.h"
#include "raytrace/scene.h"
#include "renderer/reyes/xform.h"

namespace shl::reyes {

class TraceSpace {
 public:
  TraceSpace() = default;  // camera space itself
  // The rotation part of cameraFromWorld's inverse (camera space when that
  // is degenerate or already aligned).
  static TraceSpace AlignedWith(const Xform& cameraFromWorld);

  bool Rotated() const { return rotated_; }
  Vec3 FromCamera(const Vec3& v) const { return rotated_ ? traceFromCamera_ * v : v; }
  Vec3 ToCamera(const Vec3& v) const { return rotated_ ? cameraFromTrace_ * v : v; }
  // A camera-space mesh's positions and normals into this space.
  void FromCamera(TriangleMesh& mesh) const;
  // A placement (scene from an instance's space) whose scene is camera space.
  Mat4 FromCamera(const Mat4& cameraFromObject) const;

  // Scene::Occluded / Scene::Intersect of camera-space rays on a scene
  // built in this space: the answers are as for camera space (tfar, hits
  // with camera-space normals).
  void Occluded(const Scene& scene, std::span<Ray> rays) const;
  // Occluded for callers that read only each ray's Blocked() afterwards:
  // the rays are turned in place (no copy), their origins and directions
  // left in this space.
  void OccludedInPlace(const Scene& scene, std::span<Ray> rays) const;
  // --- gather6: camera-space rays turned into this space in place (what
  // OccludedInPlace does before tracing), for callers that make their rays
  // in this space (RayScene::OccludedInTraceSpace).
  void RaysFromCamera(std::span<Ray> rays) const;
  // Every ray's mask is replaced by mask (the ray kind's, raykinds).
  void Intersect(const Scene& scene, std::span<const Ray> rays, std::span<Hit> hits, uint32_t mask = kAllRays) const;

 private:
  bool rotated_ = false;
  Mat3 traceFromCamera_{1.0f}, cameraFromTrace_{1.0f};
};

}  // namespace shl::reyes
