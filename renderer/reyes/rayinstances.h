// Retained geometry in the ray scene: the primitives an ObjectInstance makes
// are traced as an Embree instance (raytrace::Scene::AddInstance) of one
// prototype per object, built in the instance's own space, instead of as a
// copy of their triangles per instance. A thousand instances of a mesh then
// cost one BVH of the mesh plus a small one over the instances' bounds.
//
// An instance reuses a prototype when its triangles, tessellated in its own
// space, are those of the prototype (the same lattice indices, points equal
// to a relative 1e-5): an object whose geometry depends on the attributes
// current at ObjectInstance (Basis, Orientation, ...) gets one prototype per
// distinct shape. Moving primitives and displaced ones traced with
// `Attribute "trace" "displacements"` are left to the caller (copies).
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "raytrace/scene.h"
#include "renderer/reyes/attributes.h"
#include "renderer/reyes/primitive.h"
#include "renderer/reyes/tracespace.h"
#include "renderer/reyes/xform.h"
#include "util/error.h"

namespace shl::reyes {

// What Primitive::rayInstance points to: the instance's object definition
// (kept alive, its address tells objects apart) and the transformation
// current at the ObjectInstance.
struct RayInstance {
  std::shared_ptr<const void> object;
  Xform cameraFromInstance;
};

struct RayInstancing {
  int instances = 0;   // Embree instances placed
  int prototypes = 0;  // BVHs built for them
};

struct RayGeometryParameters;

// Places the primitives of prims (each with rayInstance set, ray-visible,
// static, traced undisplaced), grouped by their instance, in scene; the
// attributes of the primitives behind geometry id g go to attributesById[g].
// The instances are placed in space (scene is built in it, tracespace.h).
// With parametersById (and camera), the surface parameters of each
// prototype's vertices go to parametersById[g] (--- raykinds). Each
// prototype mesh carries the ray kinds of its attributes (RayKindsOf).
Status AddRayInstances(std::span<const Primitive* const> prims, Scene& scene,
                       std::vector<std::shared_ptr<const Attributes>>& attributesById, RayInstancing& out,
                       const TraceSpace& space = {}, std::vector<RayGeometryParameters>* parametersById = nullptr,
                       const Camera* camera = nullptr);

}  // namespace shl::reyes
