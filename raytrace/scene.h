// A ray-tracing scene of triangle meshes and oriented disks, built once and
// then queried read-only from any number of threads.
//
// Disks are the surfels of a point cloud: a position, a normal and a radius
// per point. A ray is blocked by disk i iff it meets the plane through P_i
// with normal N_i at a t in [tnear, tfar] at a point within r_i of P_i.
// By default each disk is an Embree quad (the square circumscribing the
// disk, in its plane) with a filter function that recomputes the hit against
// the exact disk and rejects it outside the circle; Embree's own oriented
// disc points give the same answers but ran about 14x slower than triangles
// in Embree 3.13 (see DiskPrimitive and docs/bake.md for the measurements).
//
// Self-intersection rule for a point's own disk: a ray that starts exactly at
// a disk's centre (the point's position, bit for bit) meets the disk's plane
// at t = 0, and every query requires t >= tnear with tnear = bias > 0, so a
// point's own disk never occludes the point's rays, in any direction, with no
// per-primitive filtering (which would slow the ray streams down). Coplanar
// neighbours are skipped the same way; neighbours on a curved surface are
// kept out by the bias (use a bias of the order of the disk radius there).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>

#include "raytrace/mesh.h"
#include "util/error.h"
#include "util/math.h"

namespace shl {

// One ray, laid out exactly like Embree's RTCRay so that arrays of rays go
// to Embree's stream queries without a copy. After an occlusion query tfar is
// negative if the ray was blocked.
struct alignas(16) Ray {
  float orgX = 0, orgY = 0, orgZ = 0, tnear = 0;
  float dirX = 0, dirY = 0, dirZ = 1, time = 0;
  float tfar = std::numeric_limits<float>::infinity();
  uint32_t mask = 0xFFFFFFFFu, id = 0, flags = 0;

  Ray() = default;
  Ray(const Vec3& o, const Vec3& d, float near, float far) { Set(o, d, near, far); }
  void Set(const Vec3& o, const Vec3& d, float near, float far) {
    orgX = o.x, orgY = o.y, orgZ = o.z, tnear = near;
    dirX = d.x, dirY = d.y, dirZ = d.z, time = 0;
    tfar = far, mask = 0xFFFFFFFFu, id = 0, flags = 0;
  }
  Vec3 Origin() const { return {orgX, orgY, orgZ}; }
  Vec3 Direction() const { return {dirX, dirY, dirZ}; }
  // Meaningful after an occlusion query.
  bool Blocked() const { return tfar < 0; }
};

// Orthonormal tangents t, b of a unit normal n (Duff et al. 2017,
// branchless; (t, b, n) is right-handed).
inline void OrthonormalTangents(const Vec3& n, Vec3& t, Vec3& b) {
  const float s = std::copysign(1.0f, n.z);
  const float a = -1.0f / (s + n.z);
  const float c = n.x * n.y * a;
  t = Vec3(1 + s * n.x * n.x * a, s * c, -s * n.x);
  b = Vec3(c, s + n.y * n.y * a, -n.y);
}

inline constexpr uint32_t kInvalidId = 0xFFFFFFFFu;
// A geometry or ray mask that every ray or geometry meets.
inline constexpr uint32_t kAllRays = 0xFFFFFFFFu;

// The closest hit along a ray; geometry == kInvalidId when nothing was hit.
struct Hit {
  float t = std::numeric_limits<float>::infinity();
  uint32_t geometry = kInvalidId;  // as returned by AddMesh / AddDisks
  uint32_t primitive = kInvalidId; // triangle or disk index in that geometry
  Vec3 ng{0.0f};                   // geometric normal, not normalized
  // --- raykinds: the hit's barycentric coordinates in its triangle
  // (Embree's: the point is (1 - u - v) v0 + u v1 + v v2 of the triangle's
  // vertices in index order); 0 for disks.
  float u = 0, v = 0;
  bool Valid() const { return geometry != kInvalidId; }
};

// How AddDisks represents its disks; both follow the rule above.
enum class DiskPrimitive {
  Quad,        // square + exact-disk filter function (the fast default)
  EmbreeDisc,  // RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT (for comparison)
};

struct DiskOptions {
  DiskPrimitive primitive = DiskPrimitive::Quad;
  // Occluder radius = radius * radiusScale (> 0). Point clouds are usually
  // written with overlapping radii so splats cover the surface; a smaller
  // scale makes thinner, gappier occluders.
  float radiusScale = 1.0f;
};

class Scene {
 public:
  Scene();
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  // Geometry is copied into Embree's buffers; the inputs may be freed after.
  // Each call returns the geometry id hits report. name is used in errors.
  // mask is the geometry's Embree mask: a ray sees the geometry only when
  // ray.mask & mask is not 0 (the renderer's ray kinds).
  Expected<uint32_t> AddMesh(const TriangleMesh& mesh, const std::string& name = "mesh", uint32_t mask = kAllRays);
  // --- area: a moving mesh (Embree motion blur): the same triangles
  // (steps[0].indices) at steps.size() positions equally spaced over ray
  // times [0, 1], linearly interpolated between them; a ray's time picks
  // its position (one step: AddMesh).
  Expected<uint32_t> AddMovingMesh(std::span<const TriangleMesh> steps, const std::string& name = "mesh",
                                   uint32_t mask = kAllRays);
  // One disk per point. Normals need not be unit length but must not be zero;
  // radii must be positive and finite.
  Expected<uint32_t> AddDisks(std::span<const Vec3> positions, std::span<const Vec3> normals,
                              std::span<const float> radii, const std::string& name = "disks",
                              const DiskOptions& options = {});
  // --- visinst: instancing. A prototype is geometry built into a BVH of
  // its own once and placed any number of times by AddInstance (Embree
  // instances: each costs a transform and a bound, not a copy of the
  // triangles). AddPrototype returns the prototype's index.
  uint32_t AddPrototype();
  // A mesh of a prototype not yet placed; returns its index k inside the
  // prototype (0, 1, ... in the order added).
  Expected<uint32_t> AddPrototypeMesh(uint32_t prototype, const TriangleMesh& mesh, const std::string& name = "mesh",
                                      uint32_t mask = kAllRays);
  // The prototype placed by an affine sceneFromPrototype (its last row
  // 0 0 0 1; the prototype is then complete). The instance takes the
  // geometry ids [id, id + n) of the prototype's n meshes: a hit on mesh k
  // reports geometry id + k, its triangle's index, and ng in this scene's
  // space, as a copy of the mesh added by AddMesh would.
  Expected<uint32_t> AddInstance(uint32_t prototype, const Mat4& sceneFromPrototype,
                                 const std::string& name = "instance");
  size_t InstanceCount() const;

  // Builds the BVH. After this the scene is read-only and thread safe.
  Status Commit();
  bool Committed() const;

  // Occlusion, single ray.
  bool Occluded(Ray& ray) const;
  // Occlusion, a stream of incoherent rays (rtcOccluded1M; the fastest path on
  // the measured machines with several points' rays per call). Sets each
  // blocked ray's tfar negative.
  void Occluded(std::span<Ray> rays) const;
  // Occlusion, 16-wide packets (rtcOccluded16), for comparison and for
  // callers that already work in packets.
  void OccludedPackets(std::span<Ray> rays) const;

  // Closest hit (rtcIntersect1).
  Hit Intersect(const Ray& ray) const;
  // Closest hits of a stream of incoherent rays (rtcIntersect1M, in chunks
  // of at most 1024 rays): hits[k] is the hit of rays[k]; the sizes must agree.
  void Intersect(std::span<const Ray> rays, std::span<Hit> hits) const;
  // --- raykinds: the same with every ray's mask replaced by mask.
  void Intersect(std::span<const Ray> rays, std::span<Hit> hits, uint32_t mask) const;

  // Bytes Embree currently holds for this scene (BVH plus geometry buffers).
  int64_t MemoryBytes() const;
  // Triangles stored: a prototype's count once, however often it is placed.
  size_t TriangleCount() const;
  size_t DiskCount() const;
  // World-space bounds of all geometry (valid after Commit).
  Vec3 BoundsMin() const;
  Vec3 BoundsMax() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shl
