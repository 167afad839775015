#include "renderer/reyes/tracespace.h"

#include <cmath>
#include <vector>

namespace shl::reyes {

namespace {

// Rays in this space: a copy per thread, reused (the callers' rays stay in
// camera space).
std::vector<Ray>& RotatedRays() {
  thread_local std::vector<Ray> rays;
  return rays;
}

// One pass over the rays (a copy, then rotating the copy, read and wrote
// each ray twice).
void RotateRays(const Mat3& m, std::span<const Ray> from, std::vector<Ray>& to) {
  if (to.size() < from.size()) to.resize(from.size());
  for (size_t k = 0; k < from.size(); ++k) {
    const Ray& r = from[k];
    Ray& t = to[k];
    const Vec3 o = m * r.Origin(), d = m * r.Direction();
    t.orgX = o.x, t.orgY = o.y, t.orgZ = o.z, t.tnear = r.tnear;
    t.dirX = d.x, t.dirY = d.y, t.dirZ = d.z, t.time = r.time;
    t.tfar = r.tfar, t.mask = r.mask, t.id = r.id, t.flags = r.flags;
  }
}

}  // namespace

TraceSpace TraceSpace::AlignedWith(const Xform& cameraFromWorld) {
  TraceSpace s;
  // The world's axes seen from the camera, made orthonormal (Gram-Schmidt):
  // the rows of trace-from-camera.
  const DVec3 x = cameraFromWorld.Vector(DVec3(1, 0, 0)), y = cameraFromWorld.Vector(DVec3(0, 1, 0));
  const double lx = glm::length(x);
  if (!std::isfinite(lx) || lx <= 0) return s;
  const DVec3 a = x / lx;
  const DVec3 yy = y - glm::dot(y, a) * a;
  const double ly = glm::length(yy);
  if (!std::isfinite(ly) || ly <= 1e-9 * glm::length(y)) return s;
  const DVec3 b = yy / ly;
  // z as the world's z where it points (a reflection becomes a rotation:
  // a x b rather than the world's own z).
  const DVec3 c = glm::cross(a, b);
  const Mat3 cameraFromTrace{Vec3(a), Vec3(b), Vec3(c)};  // columns: the trace axes in camera space
  bool identity = true;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) identity &= std::abs(cameraFromTrace[i][j] - (i == j ? 1.f : 0.f)) < 1e-6f;
  if (identity) return s;
  s.rotated_ = true;
  s.cameraFromTrace_ = cameraFromTrace;
  s.traceFromCamera_ = glm::transpose(cameraFromTrace);
  return s;
}

void TraceSpace::FromCamera(TriangleMesh& mesh) const {
  if (!rotated_) return;
  for (Vec3& p : mesh.positions) p = traceFromCamera_ * p;
  for (Vec3& n : mesh.normals) n = traceFromCamera_ * n;
}

Mat4 TraceSpace::FromCamera(const Mat4& cameraFromObject) const {
  return rotated_ ? Mat4(traceFromCamera_) * cameraFromObject : cameraFromObject;
}

void TraceSpace::Occluded(const Scene& scene, std::span<Ray> rays) const {
  if (!rotated_) return scene.Occluded(rays);
  std::vector<Ray>& rotated = RotatedRays();
  RotateRays(traceFromCamera_, rays, rotated);
  scene.Occluded(std::span<Ray>(rotated.data(), rays.size()));
  for (size_t k = 0; k < rays.size(); ++k) rays[k].tfar = rotated[k].tfar;
}

void TraceSpace::RaysFromCamera(std::span<Ray> rays) const {
  if (!rotated_) return;
  for (Ray& r : rays) {
    const Vec3 o = traceFromCamera_ * r.Origin(), d = traceFromCamera_ * r.Direction();
    r.orgX = o.x, r.orgY = o.y, r.orgZ = o.z;
    r.dirX = d.x, r.dirY = d.y, r.dirZ = d.z;
  }
}

void TraceSpace::OccludedInPlace(const Scene& scene, std::span<Ray> rays) const {
  RaysFromCamera(rays);
  scene.Occluded(rays);
}

void TraceSpace::Intersect(const Scene& scene, std::span<const Ray> rays, std::span<Hit> hits, uint32_t mask) const {
  if (!rotated_) return scene.Intersect(rays, hits, mask);
  std::vector<Ray>& rotated = RotatedRays();
  RotateRays(traceFromCamera_, rays, rotated);
  scene.Intersect(std::span<const Ray>(rotated.data(), rays.size()), hits, mask);
  for (Hit& h : hits) h.ng = cameraFromTrace_ * h.ng;
}

}  // namespace shl::reyes
