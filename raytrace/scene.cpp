#include "raytrace/scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstring>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "util/parallel.h"

namespace shl {

// Ray must be bit-compatible with RTCRay for the zero-copy stream path.
static_assert(sizeof(Ray) == sizeof(RTCRay));
static_assert(alignof(Ray) == alignof(RTCRay));
static_assert(offsetof(Ray, tnear) == offsetof(RTCRay, tnear));
static_assert(offsetof(Ray, dirX) == offsetof(RTCRay, dir_x));
static_assert(offsetof(Ray, tfar) == offsetof(RTCRay, tfar));
static_assert(offsetof(Ray, mask) == offsetof(RTCRay, mask));
static_assert(offsetof(Ray, flags) == offsetof(RTCRay, flags));

namespace {

// Embree reports errors through a device callback; keep the first one so the
// failing call can return it as a one-line message.
struct DeviceErrors {
  std::mutex mutex;
  std::string first;
};

void OnEmbreeError(void* user, RTCError code, const char* str) {
  auto* errors = static_cast<DeviceErrors*>(user);
  std::lock_guard<std::mutex> lock(errors->mutex);
  if (errors->first.empty())
    errors->first = "embree error " + std::to_string(int(code)) + ": " + (str ? str : "");
}

// A disk as the filter function sees it: centre, squared radius, unit normal.
struct alignas(32) DiskRecord {
  float cx, cy, cz, r2;
  float nx, ny, nz, pad;
};

// Filter for the quad that stands in for disk primID: recomputes the hit
// against the exact disk (the plane through the centre, not the quad's
// rounded vertices, so a ray starting at a disk's centre meets it at t = 0
// exactly and never counts) and keeps it only if t >= tnear and the hit
// point lies within the radius. Runs for occlusion and intersection queries.
void DiskFilter(const RTCFilterFunctionNArguments* args) {
  const auto* disks = static_cast<const DiskRecord*>(args->geometryUserPtr);
  const unsigned n = args->N;
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] == 0) continue;
    const DiskRecord& d = disks[RTCHitN_primID(args->hit, n, i)];
    const float ox = RTCRayN_org_x(args->ray, n, i) - d.cx;
    const float oy = RTCRayN_org_y(args->ray, n, i) - d.cy;
    const float oz = RTCRayN_org_z(args->ray, n, i) - d.cz;
    const float dx = RTCRayN_dir_x(args->ray, n, i), dy = RTCRayN_dir_y(args->ray, n, i),
                dz = RTCRayN_dir_z(args->ray, n, i);
    const float t = -(ox * d.nx + oy * d.ny + oz * d.nz) / (dx * d.nx + dy * d.ny + dz * d.nz);
    const float hx = ox + t * dx, hy = oy + t * dy, hz = oz + t * dz;
    // NaN (a ray in the disk's plane) fails both comparisons: rejected.
    const bool inside = t >= RTCRayN_tnear(args->ray, n, i) && hx * hx + hy * hy + hz * hz <= d.r2;
    if (!inside) args->valid[i] = 0;
  }
}

bool OnMemory(void* user, ssize_t bytes, bool /*post*/) {
  static_cast<std::atomic<int64_t>*>(user)->fetch_add(int64_t(bytes), std::memory_order_relaxed);
  return true;
}

}  // namespace

struct Scene::Impl {
  DeviceErrors errors;
  std::atomic<int64_t> memory{0};
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  bool committed = false;
  size_t triangles = 0;
  size_t disks = 0;
  // Filter data of each quad-disk geometry; Embree holds raw pointers.
  std::vector<std::unique_ptr<std::vector<DiskRecord>>> diskRecords;
  Vec3 lo{0.0f}, hi{0.0f};
  // Geometry ids are chosen here (rtcAttachGeometryByID), not by Embree:
  // an instance reserves one id per mesh of its prototype.
  uint32_t nextId = 0;
  // --- visinst: prototypes (scenes of their own on this device) and, by
  // each instance's first id, the matrix taking a prototype's normals to
  // this scene's space (the cofactor matrix of its linear part).
  struct Prototype {
    RTCScene scene = nullptr;
    uint32_t meshes = 0;
    bool placed = false;
  };
  std::vector<Prototype> prototypes;
  std::unordered_map<uint32_t, Mat3> normalFromPrototype;

  Impl() {
    // Incoherent rays dominate (hemisphere gathers); the default BVH quality
    // and no compact flag were the fastest on the measured machines.
    device = rtcNewDevice("verbose=0");
    if (device) {
      rtcSetDeviceErrorFunction(device, OnEmbreeError, &errors);
      rtcSetDeviceMemoryMonitorFunction(device, OnMemory, &memory);
      scene = rtcNewScene(device);
      rtcSetSceneFlags(scene, RTC_SCENE_FLAG_NONE);
      rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
    }
  }
  ~Impl() {
    for (Prototype& p : prototypes)
      if (p.scene) rtcReleaseScene(p.scene);
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  // New, uncommitted disk geometries (nullptr when Embree is out of memory).
  RTCGeometry NewEmbreeDisks(std::span<const Vec3> positions, std::span<const Vec3> normals,
                             std::span<const float> radii, const DiskOptions& options);
  RTCGeometry NewQuadDisks(std::span<const Vec3> positions, std::span<const Vec3> normals,
                           std::span<const float> radii, const DiskOptions& options);
  // A committed triangle geometry of the steps (nullptr and a message on failure).
  RTCGeometry NewTriangles(std::span<const TriangleMesh> steps, const std::string& name, uint32_t mask,
                           std::string& error);
  // Closest hits of rays (with mask in place of each ray's own when override).
  void IntersectStream(std::span<const Ray> rays, std::span<Hit> hits, bool override, uint32_t mask) const;
  // Attaches geom to the scene under the next free id.
  uint32_t Attach(RTCGeometry geom) {
    const uint32_t id = nextId++;
    rtcAttachGeometryByID(scene, geom, id);
    return id;
  }
  // The Hit of an Embree ray hit (an instance's mesh k as geometry id + k).
  void ToHit(const RTCRayHit& rh, Hit& h) const {
    h = Hit{};
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return;
    h.t = rh.ray.tfar;
    h.primitive = rh.hit.primID;
    h.u = rh.hit.u, h.v = rh.hit.v;
    h.ng = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
    h.geometry = rh.hit.geomID;
    if (const uint32_t inst = rh.hit.instID[0]; inst != RTC_INVALID_GEOMETRY_ID) {
      h.geometry = inst + rh.hit.geomID;
      if (auto it = normalFromPrototype.find(inst); it != normalFromPrototype.end()) h.ng = it->second * h.ng;
    }
  }
  Status TakeError(const std::string& what) {
    std::lock_guard<std::mutex> lock(errors.mutex);
    if (errors.first.empty()) return {};
    std::string msg = what + ": " + errors.first;
    errors.first.clear();
    return MakeError(msg);
  }
};

Scene::Scene() : impl_(std::make_unique<Impl>()) {}
Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

Expected<uint32_t> Scene::AddMesh(const TriangleMesh& mesh, const std::string& name, uint32_t mask) {
  return AddMovingMesh(std::span<const TriangleMesh>(&mesh, 1), name, mask);
}

Expected<uint32_t> Scene::AddMovingMesh(std::span<const TriangleMesh> steps, const std::string& name, uint32_t mask) {
  if (steps.empty()) return MakeError(name + ": no time steps");
  if (!impl_->device || !impl_->scene) return MakeError(name + ": cannot create an Embree device");
  if (impl_->committed) return MakeError(name + ": scene already committed");
  const TriangleMesh& first = steps[0];
  if (Status s = first.Validate(name); !s) return s;
  if (first.TriangleCount() == 0) return MakeError(name + ": mesh has no triangles");
  for (const TriangleMesh& m : steps.subspan(1)) {
    if (m.positions.size() != first.positions.size())
      return MakeError(name + ": time steps differ in their number of points");
    for (const Vec3& p : m.positions)
      if (!IsFinite(p)) return MakeError(name + ": a point of a time step is not finite");
  }
  std::string error;
  RTCGeometry geom = impl_->NewTriangles(steps, name, mask, error);
  if (!geom) return MakeError(error);
  const uint32_t id = impl_->Attach(geom);
  rtcReleaseGeometry(geom);
  if (Status s = impl_->TakeError(name); !s) return s;
  impl_->triangles += first.TriangleCount();
  return id;
}

RTCGeometry Scene::Impl::NewTriangles(std::span<const TriangleMesh> steps, const std::string& name, uint32_t mask,
                                      std::string& error) {
  const TriangleMesh& first = steps[0];
  // Embree built without EMBREE_RAY_MASK (its own default is off; Debian's
  // has it on) ignores masks, and every ray kind would see every object:
  // refuse rather than trace wrong.
  if (mask != kAllRays && !rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_RAY_MASK_SUPPORTED)) {
    error = name + ": this Embree was built without ray masks (EMBREE_RAY_MASK), which ray kinds need";
    return nullptr;
  }
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryMask(geom, mask);
  if (steps.size() > 1) rtcSetGeometryTimeStepCount(geom, unsigned(steps.size()));
  for (size_t k = 0; k < steps.size(); ++k) {
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, unsigned(k), RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), first.positions.size()));
    if (!v) {
      rtcReleaseGeometry(geom);
      error = name + ": out of memory";
      return nullptr;
    }
    std::memcpy(v, steps[k].positions.data(), first.positions.size() * sizeof(Vec3));
  }
  auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(uint32_t), first.TriangleCount()));
  if (!idx) {
    rtcReleaseGeometry(geom);
    error = name + ": out of memory";
    return nullptr;
  }
  std::memcpy(idx, first.indices.data(), first.indices.size() * sizeof(uint32_t));
  rtcCommitGeometry(geom);
  return geom;
}

uint32_t Scene::AddPrototype() {
  impl_->prototypes.push_back({});
  return uint32_t(impl_->prototypes.size() - 1);
}

Expected<uint32_t> Scene::AddPrototypeMesh(uint32_t prototype, const TriangleMesh& mesh, const std::string& name,
                                           uint32_t mask) {
  if (!impl_->device) return MakeError(name + ": cannot create an Embree device");
  if (prototype >= impl_->prototypes.size()) return MakeError(name + ": no prototype " + std::to_string(prototype));
  Impl::Prototype& p = impl_->prototypes[prototype];
  if (p.placed) return MakeError(name + ": prototype already placed");
  if (Status s = mesh.Validate(name); !s) return s;
  if (mesh.TriangleCount() == 0) return MakeError(name + ": mesh has no triangles");
  if (!p.scene) {
    p.scene = rtcNewScene(impl_->device);
    rtcSetSceneBuildQuality(p.scene, RTC_BUILD_QUALITY_MEDIUM);
  }
  std::string error;
  RTCGeometry geom = impl_->NewTriangles(std::span<const TriangleMesh>(&mesh, 1), name, mask, error);
  if (!geom) return MakeError(error);
  const uint32_t k = p.meshes++;
  rtcAttachGeometryByID(p.scene, geom, k);
  rtcReleaseGeometry(geom);
  if (Status s = impl_->TakeError(name); !s) return s;
  impl_->triangles += mesh.TriangleCount();
  return k;
}

Expected<uint32_t> Scene::AddInstance(uint32_t prototype, const Mat4& sceneFromPrototype, const std::string& name) {
  if (!impl_->device || !impl_->scene) return MakeError(name + ": cannot create an Embree device");
  if (impl_->committed) return MakeError(name + ": scene already committed");
  if (prototype >= impl_->prototypes.size()) return MakeError(name + ": no prototype " + std::to_string(prototype));
  Impl::Prototype& p = impl_->prototypes[prototype];
  if (p.meshes == 0) return MakeError(name + ": the prototype has no meshes");
  const Mat3 linear(sceneFromPrototype);
  const float det = glm::determinant(linear);
  if (!std::isfinite(det) || det == 0) return MakeError(name + ": the instance transform is singular or not finite");
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r)
      if (!std::isfinite(sceneFromPrototype[c][r])) return MakeError(name + ": the instance transform is not finite");
  if (!p.placed) {
    rtcCommitScene(p.scene);  // its BVH, built once for every instance
    if (Status s = impl_->TakeError(name + ": building the prototype's BVH"); !s) return s;
    p.placed = true;
  }
  // Embree's 3x4 column-major layout: the images of x, y, z, then the origin.
  float xfm[12];
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r) xfm[c * 3 + r] = sceneFromPrototype[c][r];
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(geom, p.scene);
  rtcSetGeometryTransform(geom, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
  rtcCommitGeometry(geom);
  const uint32_t id = impl_->nextId;
  rtcAttachGeometryByID(impl_->scene, geom, id);
  rtcReleaseGeometry(geom);
  impl_->nextId += p.meshes;  // hits on mesh k report id + k
  if (Status s = impl_->TakeError(name); !s) return s;
  // The cofactor matrix: a transformed triangle's winding normal, as the
  // copy's (mirroring transforms turn it, as they turn a copy's).
  impl_->normalFromPrototype[id] = det * glm::transpose(glm::inverse(linear));
  return id;
}

size_t Scene::InstanceCount() const { return impl_->normalFromPrototype.size(); }

Expected<uint32_t> Scene::AddDisks(std::span<const Vec3> positions, std::span<const Vec3> normals,
                                   std::span<const float> radii, const std::string& name,
                                   const DiskOptions& options) {
  if (!impl_->device || !impl_->scene) return MakeError(name + ": cannot create an Embree device");
  if (impl_->committed) return MakeError(name + ": scene already committed");
  if (positions.size() != normals.size() || positions.size() != radii.size())
    return MakeError(name + ": positions, normals and radii differ in count");
  if (positions.empty()) return MakeError(name + ": no disks");
  if (!(options.radiusScale > 0) || !std::isfinite(options.radiusScale))
    return MakeError(name + ": occluder radius scale " + std::to_string(options.radiusScale) +
                     " is not positive and finite");
  for (size_t i = 0; i < positions.size(); ++i) {
    const std::string where = name + ": point " + std::to_string(i);
    if (!IsFinite(positions[i])) return MakeError(where + ": position is not finite");
    const float n2 = glm::dot(normals[i], normals[i]);
    if (!std::isfinite(n2)) return MakeError(where + ": normal is not finite");
    if (n2 < 1e-12f) return MakeError(where + ": normal is zero (disks need an orientation)");
    if (!(radii[i] > 0) || !std::isfinite(radii[i]))
      return MakeError(where + ": radius " + std::to_string(radii[i]) + " is not positive and finite");
  }
  if (positions.size() > (size_t(1) << 30)) return MakeError(name + ": too many disks");
  const RTCGeometry geom = options.primitive == DiskPrimitive::Quad ? impl_->NewQuadDisks(positions, normals, radii, options)
                                                                    : impl_->NewEmbreeDisks(positions, normals, radii, options);
  if (!geom) return MakeError(name + ": out of memory");
  rtcCommitGeometry(geom);
  const uint32_t id = impl_->Attach(geom);
  rtcReleaseGeometry(geom);
  if (Status s = impl_->TakeError(name); !s) return s;
  impl_->disks += positions.size();
  return id;
}

RTCGeometry Scene::Impl::NewEmbreeDisks(std::span<const Vec3> positions, std::span<const Vec3> normals,
                                  std::span<const float> radii, const DiskOptions& options) {
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                                                        4 * sizeof(float), positions.size()));
  auto* n = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_NORMAL, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), positions.size()));
  if (!v || !n) {
    rtcReleaseGeometry(geom);
    return nullptr;
  }
  for (size_t i = 0; i < positions.size(); ++i) {
    v[4 * i + 0] = positions[i].x;
    v[4 * i + 1] = positions[i].y;
    v[4 * i + 2] = positions[i].z;
    v[4 * i + 3] = radii[i] * options.radiusScale;
    const Vec3 nn = glm::normalize(normals[i]);
    n[3 * i + 0] = nn.x;
    n[3 * i + 1] = nn.y;
    n[3 * i + 2] = nn.z;
  }
  return geom;
}

RTCGeometry Scene::Impl::NewQuadDisks(std::span<const Vec3> positions, std::span<const Vec3> normals,
                                std::span<const float> radii, const DiskOptions& options) {
  const size_t count = positions.size();
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_QUAD);
  auto* v = static_cast<float*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4 * count));
  auto* idx = static_cast<uint32_t*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, 4 * sizeof(uint32_t), count));
  auto records = std::make_unique<std::vector<DiskRecord>>();
  if (!v || !idx) {
    rtcReleaseGeometry(geom);
    return nullptr;
  }
  records->resize(count);
  // The square's half side is the radius grown by a few ulps so that float
  // rounding of its corners never trims the disk's rim.
  ParallelFor(0, int64_t(count), 4096, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      const Vec3 c = positions[i];
      const Vec3 nn = glm::normalize(normals[i]);
      const float r = radii[i] * options.radiusScale;
      Vec3 t, bt;
      OrthonormalTangents(nn, t, bt);
      const float h = r * (1.0f + 1e-5f);
      const Vec3 corners[4] = {c - h * t - h * bt, c + h * t - h * bt, c + h * t + h * bt, c - h * t + h * bt};
      for (int k = 0; k < 4; ++k) {
        v[12 * i + 3 * k + 0] = corners[k].x;
        v[12 * i + 3 * k + 1] = corners[k].y;
        v[12 * i + 3 * k + 2] = corners[k].z;
        idx[4 * i + k] = uint32_t(4 * i + k);
      }
      (*records)[i] = DiskRecord{c.x, c.y, c.z, r * r, nn.x, nn.y, nn.z, 0.0f};
    }
  });
  rtcSetGeometryUserData(geom, records->data());
  rtcSetGeometryOccludedFilterFunction(geom, DiskFilter);
  rtcSetGeometryIntersectFilterFunction(geom, DiskFilter);
  memory.fetch_add(int64_t(count * sizeof(DiskRecord)), std::memory_order_relaxed);
  diskRecords.push_back(std::move(records));
  return geom;
}

Status Scene::Commit() {
  if (!impl_->scene) return MakeError("cannot create an Embree device");
  if (impl_->committed) return {};
  rtcCommitScene(impl_->scene);
  if (Status s = impl_->TakeError("building the BVH"); !s) return s;
  RTCBounds b;
  rtcGetSceneBounds(impl_->scene, &b);
  impl_->lo = {b.lower_x, b.lower_y, b.lower_z};
  impl_->hi = {b.upper_x, b.upper_y, b.upper_z};
  impl_->committed = true;
  return {};
}

bool Scene::Committed() const { return impl_->committed; }

bool Scene::Occluded(Ray& ray) const {
  DCHECK(impl_->committed);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcOccluded1(impl_->scene, &ctx, reinterpret_cast<RTCRay*>(&ray));
  return ray.Blocked();
}

void Scene::Occluded(std::span<Ray> rays) const {
  DCHECK(impl_->committed);
  if (rays.empty()) return;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  rtcOccluded1M(impl_->scene, &ctx, reinterpret_cast<RTCRay*>(rays.data()), unsigned(rays.size()),
                sizeof(Ray));
}

void Scene::OccludedPackets(std::span<Ray> rays) const {
  DCHECK(impl_->committed);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  for (size_t base = 0; base < rays.size(); base += 16) {
    const size_t n = std::min<size_t>(16, rays.size() - base);
    alignas(64) RTCRay16 p;
    alignas(64) int valid[16];
    for (size_t k = 0; k < 16; ++k) {
      const Ray& r = rays[base + std::min(k, n - 1)];
      valid[k] = k < n ? -1 : 0;
      p.org_x[k] = r.orgX, p.org_y[k] = r.orgY, p.org_z[k] = r.orgZ, p.tnear[k] = r.tnear;
      p.dir_x[k] = r.dirX, p.dir_y[k] = r.dirY, p.dir_z[k] = r.dirZ, p.time[k] = r.time;
      p.tfar[k] = r.tfar, p.mask[k] = r.mask, p.id[k] = r.id, p.flags[k] = r.flags;
    }
    rtcOccluded16(valid, impl_->scene, &ctx, &p);
    for (size_t k = 0; k < n; ++k) rays[base + k].tfar = p.tfar[k];
  }
}

Hit Scene::Intersect(const Ray& ray) const {
  DCHECK(impl_->committed);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  std::memcpy(&rh.ray, &ray, sizeof(RTCRay));
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  Hit h;
  impl_->ToHit(rh, h);
  return h;
}

void Scene::Intersect(std::span<const Ray> rays, std::span<Hit> hits) const {
  impl_->IntersectStream(rays, hits, false, 0);
}

void Scene::Intersect(std::span<const Ray> rays, std::span<Hit> hits, uint32_t mask) const {
  impl_->IntersectStream(rays, hits, true, mask);
}

void Scene::Impl::IntersectStream(std::span<const Ray> rays, std::span<Hit> hits, bool override, uint32_t mask) const {
  DCHECK(committed);
  DCHECK(rays.size() == hits.size());
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  constexpr size_t kChunk = 1024;  // RTCRayHit is 80 bytes: 80 KB on the stack
  RTCRayHit chunk[kChunk];
  for (size_t base = 0; base < rays.size(); base += kChunk) {
    const size_t n = std::min(kChunk, rays.size() - base);
    for (size_t k = 0; k < n; ++k) {
      std::memcpy(&chunk[k].ray, &rays[base + k], sizeof(RTCRay));
      if (override) chunk[k].ray.mask = mask;
      chunk[k].hit.geomID = chunk[k].hit.primID = chunk[k].hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect1M(scene, &ctx, chunk, unsigned(n), sizeof(RTCRayHit));
    for (size_t k = 0; k < n; ++k) {
      ToHit(chunk[k], hits[base + k]);
    }
  }
}

int64_t Scene::MemoryBytes() const { return impl_->memory.load(std::memory_order_relaxed); }
size_t Scene::TriangleCount() const { return impl_->triangles; }
size_t Scene::DiskCount() const { return impl_->disks; }
Vec3 Scene::BoundsMin() const { return impl_->lo; }
Vec3 Scene::BoundsMax() const { return impl_->hi; }

}  // namespace shl
