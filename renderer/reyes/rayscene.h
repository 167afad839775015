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
// rays (RayVisible), in camera space ("current", the space shaders trace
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

// Visibility to rays, PRMan's convention: an object is visible to the
// camera but to no ray unless an attribute says so: `Attribute "visibility"
// "int trace" [1]` (PRMan 11's name), "int diffuse" [1], "int specular" [1]
// or "int transmission" [1] (PRMan 13's defaults are all 0), or PRMan 12's
// "string transmission" other than "transparent". One scene serves every
// tracing function, so any of them makes the object visible to all rays.
bool RayVisible(const Attributes& a);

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
void TessellateForRays(const Primitive& p, TriangleMesh& mesh, const Xform* spaceFromObject = nullptr);

struct FrameShading;

// What tracing displaced geometry needs: the camera primitives dice with and
// the frame's shaders. A primitive with `Attribute "trace" "int
// displacements" [1]` and a displacement shader is diced on the lattice
// (kTraceCells x kTraceCells micropolygons, polygons too) and its
// displacement shader run on that grid before it is triangulated.
struct RayDisplacement {
  const Camera* camera = nullptr;  // null: everything is traced undisplaced
  const FrameShading* frame = nullptr;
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
  // A stream of occlusion rays (counted in raysTraced).
  void Occluded(std::span<Ray> rays) const {
    raysTraced.fetch_add(int64_t(rays.size()), std::memory_order_relaxed);
    space_.Occluded(scene_, rays);
  }
  // --- gather4: Occluded for callers that read only Blocked() afterwards
  // (the rays are left in the trace space, tracespace.h; no copy)
  void OccludedInPlace(std::span<Ray> rays) const {
    raysTraced.fetch_add(int64_t(rays.size()), std::memory_order_relaxed);
    space_.OccludedInPlace(scene_, rays);
  }
  // --- trace: closest hits of a stream of rays (counted in raysTraced
  // unless count is false: a walk past several surfaces counts its rays once)
  void Intersect(std::span<const Ray> rays, std::span<Hit> hits, bool count = true) const {
    if (count) raysTraced.fetch_add(int64_t(rays.size()), std::memory_order_relaxed);
    space_.Intersect(scene_, rays, hits);
  }
  double buildSeconds = 0;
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
};

}  // namespace shl::reyes
