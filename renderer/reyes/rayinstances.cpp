#include "renderer/reyes/rayinstances.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "renderer/reyes/rayscene.h"

namespace shl::reyes {
namespace {

// The primitives of one instance, in the order they were made, and the
// distinct attributes among them ("slots", in order of first use): one
// prototype mesh per slot, so a hit knows its attributes.
struct Group {
  const RayInstance* instance = nullptr;
  std::vector<const Primitive*> prims;
};

struct Shape {
  std::vector<std::shared_ptr<const Attributes>> slots;
  std::vector<TriangleMesh> meshes;  // by slot, in the instance's space
  std::vector<uint32_t> kinds;       // by slot: the ray kinds its mesh is visible to
  std::vector<std::vector<float>> parameters;  // --- raykinds: by slot, when kept
};

Shape Tessellate(const Group& g, const Camera* camera) {
  Shape s;
  const Xform instanceFromCamera = g.instance->cameraFromInstance.Inverse();
  for (const Primitive* p : g.prims) {
    size_t slot = 0;
    while (slot < s.slots.size() && s.slots[slot].get() != p->attributes.get()) ++slot;
    if (slot == s.slots.size()) {
      s.slots.push_back(p->attributes);
      s.meshes.emplace_back();
      s.kinds.push_back(RayKindsOf(*p->attributes));
      s.parameters.emplace_back();
    }
    const Xform instanceFromObject = p->cameraFromObject.Then(instanceFromCamera);
    TessellateForRays(*p, s.meshes[slot], &instanceFromObject, camera ? &s.parameters[slot] : nullptr, camera);
  }
  return s;
}

bool SameShape(const std::vector<TriangleMesh>& a, const std::vector<TriangleMesh>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k) {
    if (a[k].indices != b[k].indices || a[k].positions.size() != b[k].positions.size()) return false;
    float scale = 0;
    for (const Vec3& p : a[k].positions) scale = std::max({scale, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    const float tolerance = 1e-5f * std::max(scale, 1e-30f);
    for (size_t i = 0; i < a[k].positions.size(); ++i) {
      const Vec3 d = glm::abs(a[k].positions[i] - b[k].positions[i]);
      if (!(std::max({d.x, d.y, d.z}) <= tolerance)) return false;
    }
  }
  return true;
}

// A prototype built in the scene: its slots' meshes (kept to compare later
// instances with) and which slot each of its Embree meshes is.
struct Prototype {
  bool mirrored = false;
  std::vector<TriangleMesh> meshes;
  std::vector<uint32_t> kinds;
  std::vector<size_t> slotOfMesh;
  uint32_t id = 0;
  // --- raykinds: by slot, the parameters of its mesh's vertices (when kept)
  std::vector<std::shared_ptr<const RayParameters>> parameters;
};

// The instance transform as the column-major matrix raytrace/ takes
// (Xform maps row vectors: p' = p M, translation in m[12..14]).
Mat4 ToMat4(const Xform& x) {
  Mat4 m(1.0f);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r) m[c][r] = float(x(c, r));
  return m;
}

}  // namespace

Status AddRayInstances(std::span<const Primitive* const> prims, Scene& scene,
                       std::vector<std::shared_ptr<const Attributes>>& attributesById, RayInstancing& out,
                       const TraceSpace& space, std::vector<RayGeometryParameters>* parametersById,
                       const Camera* camera) {
  if (!parametersById) camera = nullptr;
  std::vector<Group> groups;
  std::unordered_map<const RayInstance*, size_t> groupOf;
  for (const Primitive* p : prims) {
    auto [it, fresh] = groupOf.try_emplace(p->rayInstance.get(), groups.size());
    if (fresh) groups.push_back({p->rayInstance.get(), {}});
    groups[it->second].prims.push_back(p);
  }
  std::map<const void*, std::vector<Prototype>> prototypes;  // by object
  for (const Group& g : groups) {
    Shape shape = Tessellate(g, camera);
    // Slots without triangles (a degenerate piece) have no mesh.
    std::vector<size_t> slotOfMesh;
    for (size_t k = 0; k < shape.meshes.size(); ++k)
      if (!shape.meshes[k].indices.empty()) slotOfMesh.push_back(k);
    if (slotOfMesh.empty()) continue;
    const bool mirrored = g.instance->cameraFromInstance.Det3() < 0;
    std::vector<Prototype>& candidates = prototypes[g.instance->object.get()];
    const Prototype* proto = nullptr;
    for (const Prototype& c : candidates)
      if (c.mirrored == mirrored && c.slotOfMesh == slotOfMesh && c.kinds == shape.kinds &&
          SameShape(c.meshes, shape.meshes))
        proto = &c;
    if (!proto) {
      Prototype fresh;
      fresh.mirrored = mirrored;
      fresh.slotOfMesh = slotOfMesh;
      fresh.id = scene.AddPrototype();
      for (size_t slot : slotOfMesh)
        if (auto k = scene.AddPrototypeMesh(fresh.id, shape.meshes[slot], "instanced ray-traced geometry",
                                            shape.kinds[slot]);
            !k)
          return k.status();
      if (camera)
        for (size_t slot = 0; slot < shape.meshes.size(); ++slot) {
          auto kept = std::make_shared<RayParameters>();
          kept->indices = shape.meshes[slot].indices;
          kept->values = std::move(shape.parameters[slot]);
          kept->values.shrink_to_fit();
          fresh.parameters.push_back(std::move(kept));
        }
      fresh.kinds = shape.kinds;
      fresh.meshes = std::move(shape.meshes);
      candidates.push_back(std::move(fresh));
      proto = &candidates.back();
      ++out.prototypes;
    }
    auto id = scene.AddInstance(proto->id, space.FromCamera(ToMat4(g.instance->cameraFromInstance)), "ray-traced instance");
    if (!id) return id.status();
    ++out.instances;
    if (attributesById.size() < *id + slotOfMesh.size()) attributesById.resize(*id + slotOfMesh.size());
    for (size_t k = 0; k < slotOfMesh.size(); ++k) attributesById[*id + k] = shape.slots[slotOfMesh[k]];
    if (camera && !proto->parameters.empty()) {
      if (parametersById->size() < *id + slotOfMesh.size()) parametersById->resize(*id + slotOfMesh.size());
      const Mat3 linear(ToMat4(g.instance->cameraFromInstance));
      for (size_t k = 0; k < slotOfMesh.size(); ++k)
        (*parametersById)[*id + k] = {proto->parameters[slotOfMesh[k]], true, linear};
    }
  }
  return {};
}

}  // namespace shl::reyes
