// The frame's ray scene in shrender: its ray-visible geometry as a
// raytrace::Scene (Embree stays inside raytrace/), which the shading
// functions of raytracing.h trace through.
//
// The scene is built once per frame, before the buckets start, and only
// when a shader bound in the frame calls a tracing function (a frame without
// one builds nothing); it is read-only afterwards and shared by every bucket
// thread. It is built before the hider runs because the hider frees each
// primitive after its last bucket.
//
// Geometry: every primitive of the frame whose attributes make it visible to
// rays (RayKindsOf not 0), in camera space ("current", the space shaders trace
// in; Embree holds it turned to the world's axes, tracespace.h),
// undisplaced and untrimmed. A piece of a parametric surface is
// evaluated on a fixed lattice of its parameter range: 1 x 1 cells for flat
// bilinear patches (polygons), kTraceCells x kTraceCells cells for everything
// else (quadrics, bicubic and NURBS patches, subdivision faces, curves, point
// discs); two triangles per cell. Primitives of the same attributes share one
// Embree mesh, so a hit's attributes (its colour) are known. Primitives made
// by ObjectInstance are Embree instances of one prototype per object
// (rayinstances.h).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "raytrace/scene.h"
#include "renderer/reyes/attributes.h"
#include "renderer/reyes/rayinstances.h"
#include "renderer/reyes/primitive.h"
#include "renderer/reyes/tracespace.h"
#include "util/error.h"

namespace shl::reyes {

inline constexpr int kTraceCells = 24;

// --- raykinds: the kinds of rays, PRMan's: each tracing function casts one
// kind and sees only the objects visible to it (Embree geometry masks, one
// bit per kind). transmission() and ray-traced shadows (shadow("raytrace"),
// area lights) cast transmission rays; occlusion(), gather() and
// indirectdiffuse() diffuse rays; trace() specular rays.
enum class RayKind : uint32_t { Transmission = 1, Diffuse = 2, Specular = 4 };
inline uint32_t MaskOf(RayKind k) { return uint32_t(k); }

// The ray kinds an object is visible to, PRMan's convention: visible to the
// camera but to no ray unless `Attribute "visibility"` says so: "int
// diffuse", "int specular", "int transmission" (PRMan 13's names, all 0 by
// default) and PRMan 12's "string transmission" ("transparent", the
// default, casts no shadows; "opaque", "Os" and "shader" do) each give
// their kind; "int trace" [1] (PRMan 11's name for every traced ray) gives
// every kind the others do not name.
uint32_t RayKindsOf(const Attributes& a);

// What a transmission ray takes as a surface's opacity: the Opacity
// attribute ("primitive"), its surface shader's Oi run at the hit
// ("shader", the default, PRMan's `Attribute "shade" "transmissionhitmode"`),
// or fully opaque (PRMan 12's "string transmission" "opaque"; "Os" is
// "primitive", "shader" "shader").
enum class TransmissionHit { Primitive, Shader, Opaque };
TransmissionHit TransmissionHitOf(const Attributes& a);

// True when a shader of the frame may run the surface shaders of ray hits
// (trace(), indirectdiffuse(), transmission(), shadow(), gather() with a
// "surface:" output): the ray scene then keeps the surface parameters of
// its triangles' vertices (RayScene::HitParameters).
bool FrameShadesHits(const std::vector<std::unique_ptr<Primitive>>& prims, const std::vector<Light>& lights);

// True when a shader of the frame (surface, displacement, atmosphere of a
// primitive, or a light) calls gather, occlusion, indirectdiffuse, trace or
// transmission.
bool FrameTraces(const std::vector<std::unique_ptr<Primitive>>& prims, const std::vector<Light>& lights);

// The camera-space lattice of one parametric piece (see above): (cells + 1)^2
// points, row by row along u, then v; flip is true when the surface's Ng is
// -(dPdu x dPdv) (orientation and handedness, as Dice flips it).
struct RayLattice {
  int cells = 1;
  std::vector<Vec3> points;
  bool flip = false;
  const ParametricSurface* surface = nullptr;  // the piece (during the visit)
};

// Calls visit with the lattice of every parametric piece of p (pieces with
// NaN or infinite points are left out). With spaceFromObject the points are
// in that space instead of camera space (an instance's own space), wound as
// in camera space (flip is the camera-space lattice's), so that the mesh
// placed by spaceFromCamera's inverse has the camera-space winding.
void ForEachRayLattice(const Primitive& p, const std::function<void(const RayLattice&)>& visit,
                       const Xform* spaceFromObject = nullptr);

// Appends the camera-space triangles of p (see above) to mesh, or those in
// the space of spaceFromObject.
// With parameters (and camera), each vertex's kHitValues go to parameters
// too (--- raykinds).
void TessellateForRays(const Primitive& p, TriangleMesh& mesh, const Xform* spaceFromObject = nullptr,
                       std::vector<float>* parameters = nullptr, const Camera* camera = nullptr);

struct FrameShading;

// What tracing displaced geometry needs: the camera primitives dice with and
// the frame's shaders. A primitive with `Attribute "trace" "int
// displacements" [1]` and a displacement shader is diced on the lattice
// (kTraceCells x kTraceCells micropolygons, polygons too) and its
// displacement shader run on that grid before it is triangulated.
struct RayDisplacement {
  const Camera* camera = nullptr;  // null: everything is traced undisplaced
  const FrameShading* frame = nullptr;
  // --- raykinds: keep each triangle's surface parameters for hit shading
  // (needs camera; FrameShadesHits).
  bool hitParameters = false;
};

// --- raykinds: the surface parameters hit shading reads at a ray hit,
// interpolated from the hit triangle's vertices (the piece diced at its ray
// lattice) with the hit's barycentric coordinates.
struct HitSurface {
  float u = 0, v = 0, s = 0, t = 0;
  Vec3 dPdu{0.0f}, dPdv{0.0f};  // camera space
};

// The values of a geometry's vertices (kHitValues floats each: u, v, s, t,
// dPdu, dPdv, in the space of its points) and its triangles' vertex indices.
inline constexpr int kHitValues = 10;
struct RayParameters {
  std::vector<uint32_t> indices;
  std::vector<float> values;
};

// A geometry's parameters (null: none kept) and, for an instance's meshes,
// the matrix taking the prototype's vectors to camera space.
struct RayGeometryParameters {
  std::shared_ptr<const RayParameters> parameters;
  bool instanced = false;
  Mat3 cameraFromPrototype{1.0f};
};

class RayScene {
 public:
  // The scene of prims' ray-visible geometry (committed).
  // Moving primitives (motion.h) over a shutter [open, close] with
  // close > open are Embree motion-blurred meshes of their own: a ray's
  // time in [0, 1] is the fraction of the shutter (rays at time 0, the
  // default, see the geometry where Reyes shades it).
  static Expected<std::shared_ptr<const RayScene>> Build(const std::vector<std::unique_ptr<Primitive>>& prims,
                                                         float shutterOpen = 0, float shutterClose = 0,
                                                         const RayDisplacement& displace = {});

  const Scene& scene() const { return scene_; }
  // The attributes of the primitives that make up geometry id g.
  const Attributes* AttributesOf(uint32_t g) const {
    return g < attributes_.size() ? attributes_[g].get() : nullptr;
  }
  // A stream of occlusion rays of one kind (counted in raysTraced); their
  // masks are set to the kind's.
  void Occluded(std::span<Ray> rays, RayKind kind) const {
    raysTraced.fetch_add(int64_t(rays.size()), std::memory_order_relaxed);
    for (Ray& r : rays) r.mask = MaskOf(kind);
    space_.Occluded(scene_, rays);
  }
  // --- gather4: Occluded for callers that read only Blocked() afterwards
  // (the rays are left in the trace space, tracespace.h; no copy)
  void OccludedInPlace(std::span<Ray> rays, RayKind kind) const {
    raysTraced.fetch_add(int64_t(rays.size()), std::memory_order_relaxed);
    for (Ray& r : rays) r.mask = MaskOf(kind);
    space_.OccludedInPlace(scene_, rays);
  }
  // --- gather6: the space the scene is traced in (tracespace.h), and
  // Occluded for rays made in that space already (their origins and
  // directions TraceSpace::FromCamera's, their masks MaskOf their kind's):
  // gather batches make their rays so directly instead of turning and
  // masking each camera-space ray on the way in.
  const TraceSpace& space() const { return space_; }
  void OccludedInTraceSpace(std::span<Ray> rays) const {
    raysTraced.fetch_add(int64_t(rays.size()), std::memory_order_relaxed);
    scene_.Occluded(rays);
  }
  // --- trace: closest hits of a stream of rays of one kind (counted in
  // raysTraced unless count is false: a walk past several surfaces counts
  // its rays once)
  void Intersect(std::span<const Ray> rays, std::span<Hit> hits, RayKind kind, bool count = true) const {
    if (count) raysTraced.fetch_add(int64_t(rays.size()), std::memory_order_relaxed);
    space_.Intersect(scene_, rays, hits, MaskOf(kind));
  }
  // --- raykinds: the attributes a shader run at a hit on geometry g sees:
  // g's without their displacement shader (the traced surface is where the
  // ray met it, displaced already or traced undisplaced: shading the hit
  // must not move it again).
  const Attributes* HitAttributesOf(uint32_t g) const {
    return g < hitAttributes_.size() ? hitAttributes_[g].get() : nullptr;
  }
  // --- raykinds: how transmission rays take geometry g's opacity
  // (TransmissionHitOf its attributes, found once at the build).
  TransmissionHit TransmissionHitOfGeometry(uint32_t g) const {
    return g < transmissionHits_.size() ? transmissionHits_[g] : TransmissionHit::Opaque;
  }
  // Whether some geometry lets transmission rays through in part (not
  // TransmissionHit::Opaque): shadow rays must then walk their hits.
  bool AnyTransmissive() const { return anyTransmissive_; }
  // --- raykinds: the surface parameters at hit h (false when the scene
  // keeps none for its geometry: built without hitParameters, or disks).
  bool HitParameters(const Hit& h, HitSurface& out) const;
  double buildSeconds = 0;
  // --- raykinds: Embree's memory and the hit parameters kept (--stats)
  int64_t MemoryBytes() const { return scene_.MemoryBytes() + hitParameterBytes_; }
  // Pieces whose displacement failed (traced undisplaced) and the first message.
  int displacementErrors = 0;
  std::string firstDisplacementError;
  mutable std::atomic<int64_t> raysTraced{0};  // by the frame's shaders
  // --- mblur: some geometry moves over the shutter (rays then carry times, RayTimes)
  bool moving = false;
  RayInstancing instancing;  // --- visinst: ObjectInstance as Embree instances

 private:
  Scene scene_;
  std::vector<std::shared_ptr<const Attributes>> attributes_;  // by geometry id
  // --- gather4: scene_ is built in this rotation of camera space (tracespace.h)
  TraceSpace space_;
  std::vector<RayGeometryParameters> parameters_;  // --- raykinds: by geometry id
  int64_t hitParameterBytes_ = 0;
  std::vector<TransmissionHit> transmissionHits_;  // by geometry id
  bool anyTransmissive_ = false;
  std::vector<std::shared_ptr<const Attributes>> hitAttributes_;  // by geometry id
};

}  // namespace shl::reyes
