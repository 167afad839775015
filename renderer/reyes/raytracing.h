// Ray tracing inside shrender: the frame's ray-visible geometry as a
// raytrace::Scene (Embree stays inside raytrace/), and the shading functions
// that trace through it (occlusion(), gather()).
//
// The scene is built once per frame, before the buckets start, and only
// when a shader bound in the frame calls a tracing function (a frame without
// one builds nothing); it is read-only afterwards and shared by every bucket
// thread. It is built before the hider runs because the hider frees each
// primitive after its last bucket.
//
// Geometry: every primitive of the frame whose attributes make it visible to
// rays (RayVisible), in camera space ("current", the space shaders trace
// in), undisplaced and untrimmed. A piece of a parametric surface is
// evaluated on a fixed lattice of its parameter range: 1 x 1 cells for flat
// bilinear patches (polygons), kTraceCells x kTraceCells cells for everything
// else (quadrics, bicubic and NURBS patches, subdivision faces, curves, point
// discs); two triangles per cell. Primitives of the same attributes share one
// Embree mesh, so a hit's attributes (its colour) are known.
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
#include "renderer/reyes/primitive.h"
#include "renderer/sl/vm.h"
#include "util/error.h"

namespace shl::reyes {

class OnceWarnings;

inline constexpr int kTraceCells = 24;

// Visibility to rays: Attribute "visibility" "int trace" / "transmission" /
// "diffuse" / "specular". When any of them is given, the object is ray-visible
// iff one of them is nonzero; when none is given it is visible (unlike
// PRMan, whose default is invisible: a bake pass expects the scene it
// renders to occlude itself).
bool RayVisible(const Attributes& a);

// True when a shader of the frame (surface, displacement, atmosphere of a
// primitive, or a light) calls gather, occlusion, indirectdiffuse, trace or
// transmission.
bool FrameTraces(const std::vector<std::unique_ptr<Primitive>>& prims, const std::vector<Light>& lights);

// Appends the camera-space triangles of p (see above) to mesh.
void TessellateForRays(const Primitive& p, TriangleMesh& mesh);

class RayScene {
 public:
  // The scene of prims' ray-visible geometry (committed).
  static Expected<std::shared_ptr<const RayScene>> Build(const std::vector<std::unique_ptr<Primitive>>& prims);

  const Scene& scene() const { return scene_; }
  // The attributes of the primitives that make up geometry id g.
  const Attributes* AttributesOf(uint32_t g) const {
    return g < attributes_.size() ? attributes_[g].get() : nullptr;
  }
  // A stream of occlusion rays (counted in raysTraced).
  void Occluded(std::vector<Ray>& rays) const {
    raysTraced.fetch_add(int64_t(rays.size()), std::memory_order_relaxed);
    scene_.Occluded(std::span<Ray>(rays));
  }
  // --- trace: closest hits of a stream of rays (counted in raysTraced)
  void Intersect(std::span<const Ray> rays, std::span<Hit> hits) const {
    raysTraced.fetch_add(int64_t(rays.size()), std::memory_order_relaxed);
    scene_.Intersect(rays, hits);
  }
  double buildSeconds = 0;
  mutable std::atomic<int64_t> raysTraced{0};  // by the frame's shaders

 private:
  Scene scene_;
  std::vector<std::shared_ptr<const Attributes>> attributes_;  // by geometry id
};

// --- trace: walks each ray of batch through the surfaces it crosses,
// closest hits first, traced as streams over all rays still walking:
// visit(k, hit) sees ray k's next hit and returns true to step past it (at
// most 64 hits per ray). Counts batch's rays in raysTraced.
void WalkHits(const RayScene& rays, std::span<const Ray> batch, const std::function<bool(size_t, const Hit&)>& visit);

// Per-point default ray bias from the micropolygon size (half the diagonal
// of the grid's micropolygons); 0 when the points are not a grid.
float MicropolygonBias(const Grid* grid, int i);

// occlusion(P, N, samples, ...): the occluded fraction of the cosine-weighted
// cone around N for each active point. Options "maxdist", "coneangle",
// "bias", "hitsides" ("both", "front", "back").
Status TraceOcclusion(const RayScene& rays, const Grid* grid, int n, const uint8_t* mask,
                      const std::vector<sl::NamedArg>& args, const std::vector<sl::NamedArg>& options, float* out);

// One gather() ray that hit: the shading point, the ray and the hit.
struct GatherHit {
  int point = 0;
  Ray ray;
  Hit hit;
};

// One sample of gather(): see docs/render.md for the outputs. The hits go
// to *hits when "surface:..." outputs are asked for (null: not kept). Bad
// directions are reported once through warnings (null: not reported).
Status TraceGather(const RayScene& rays, const Grid* grid, const sl::GatherQuery& q, uint8_t* hit,
                   std::vector<GatherHit>* hits = nullptr, OnceWarnings* warnings = nullptr);

// True when q asks for an output of the hit's surface shader ("surface:...")
// and this thread is not already shading hits.
bool GatherShadesHits(const sl::GatherQuery& q);

// Runs the hit objects' surface shaders (with their lights) on grids of the
// hit points, one grid per attribute set (hitshading.h), and writes q's
// "surface:Ci", "surface:Oi" and "surface:name" outputs (the shader's
// output variable or global of that name; 0 where it has none). Hits found
// while shading a hit are not shaded again (they keep the hit object's
// Color and Opacity).
Status ShadeGatherHits(const RayScene& rays, const struct FrameShading& frame, const sl::GatherQuery& q,
                       const std::vector<GatherHit>& hits);

}  // namespace shl::reyes
