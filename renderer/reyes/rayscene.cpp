#include "renderer/reyes/rayscene.h"

#include <chrono>
#include <cmath>
#include <functional>
#include <map>

#include "renderer/reyes/arealight.h"

namespace shl::reyes {

bool RayVisible(const Attributes& a) {
  bool given = false, visible = false;
  for (const char* kind : {"visibility:trace", "visibility:transmission", "visibility:diffuse", "visibility:specular"}) {
    auto it = a.userAttributes.find(kind);
    if (it == a.userAttributes.end() || it->second.f.empty()) continue;
    given = true;
    visible |= it->second.f[0] != 0;
  }
  return !given || visible;
}

namespace {

bool ProgramTraces(const sl::Program* p) {
  if (!p) return false;
  for (const sl::Instr& in : p->code)
    if (in.op == sl::Op::GatherBegin) return true;
  for (const std::string& call : p->calls)
    for (const char* name : {"occlusion(", "indirectdiffuse(", "trace(", "transmission("})
      if (call.rfind(name, 0) == 0) return true;
  return false;
}

bool BindingTraces(const std::shared_ptr<const ShaderBinding>& b) { return b && ProgramTraces(b->program.get()); }

}  // namespace

bool FrameTraces(const std::vector<std::unique_ptr<Primitive>>& prims, const std::vector<Light>& lights) {
  for (const Light& l : lights) {
    if (ProgramTraces(l.shader.program.get())) return true;
    // Area lights with shadows trace toward their samples.
    if (l.area && !l.geometry.empty() && l.geometry[0]->attributes && AreaLightSettingsOf(*l.geometry[0]->attributes).shadows)
      return true;
  }
  const Attributes* last = nullptr;  // neighbours mostly share their attributes
  for (const auto& p : prims) {
    const Attributes* a = p->attributes.get();
    if (!a || a == last) continue;
    last = a;
    if (BindingTraces(a->surface) || BindingTraces(a->displacement) || BindingTraces(a->atmosphere)) return true;
  }
  return false;
}

void ForEachRayLattice(const Primitive& root, const std::function<void(const RayLattice&)>& visit) {
  const auto* s = dynamic_cast<const ParametricSurface*>(&root);
  if (!s) {
    // Not a parametric surface (none today): split until the pieces are.
    std::vector<std::unique_ptr<Primitive>> pieces;
    root.Split(true, pieces);
    for (const auto& piece : pieces)
      if (dynamic_cast<const ParametricSurface*>(piece.get())) ForEachRayLattice(*piece, visit);
    return;
  }
  RayLattice lattice;
  // Flat bilinear patches (polygons) need one cell.
  lattice.cells = kTraceCells;
  if (s->BoundPad() == 0) {
    const DVec3 a = s->Eval(s->u0, s->v0), b = s->Eval(s->u1, s->v0), c = s->Eval(s->u0, s->v1), d = s->Eval(s->u1, s->v1);
    const DVec3 n = glm::cross(b - a, c - a);
    const double size = glm::length(b - a) + glm::length(c - a) + glm::length(d - a);
    const double nl = glm::length(n);
    if (nl == 0 || std::abs(glm::dot(d - a, n / nl)) <= 1e-6 * size) lattice.cells = 1;
  }
  const int cells = lattice.cells, k = cells + 1;
  lattice.points.reserve(size_t(k) * size_t(k));
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      const double u = s->u0 + (s->u1 - s->u0) * i / cells, v = s->v0 + (s->v1 - s->v0) * j / cells;
      const DVec3 p = root.cameraFromObject.Point(s->Eval(u, v));
      // NaN or infinite points: the primitive is left out.
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return;
      lattice.points.push_back(Vec3(p));
    }
  const Attributes& at = *root.attributes;
  lattice.flip = (!at.absoluteOrientation && root.cameraFromObject.Det3() < 0) != at.reverseOrientation;
  visit(lattice);
}

void TessellateForRays(const Primitive& root, TriangleMesh& mesh) {
  ForEachRayLattice(root, [&](const RayLattice& lattice) {
    const uint32_t base = uint32_t(mesh.positions.size());
    mesh.positions.insert(mesh.positions.end(), lattice.points.begin(), lattice.points.end());
    // Wound so that (v1 - v0) x (v2 - v0) is the side the surface's Ng points
    // to (dPdu x dPdv, flipped as Dice flips it), for "hitsides".
    const int cells = lattice.cells, k = cells + 1;
    for (int j = 0; j < cells; ++j)
      for (int i = 0; i < cells; ++i) {
        const uint32_t a = base + uint32_t(j * k + i), b = a + 1, c = a + uint32_t(k), d = c + 1;
        if (lattice.flip) mesh.indices.insert(mesh.indices.end(), {a, d, b, a, c, d});
        else mesh.indices.insert(mesh.indices.end(), {a, b, d, a, d, c});
      }
  });
}

Expected<std::shared_ptr<const RayScene>> RayScene::Build(const std::vector<std::unique_ptr<Primitive>>& prims) {
  const auto start = std::chrono::steady_clock::now();
  auto out = std::make_shared<RayScene>();
  std::map<const Attributes*, TriangleMesh> meshes;
  std::vector<std::shared_ptr<const Attributes>> order;
  for (const auto& p : prims) {
    if (!p->attributes || !RayVisible(*p->attributes)) continue;
    auto [it, fresh] = meshes.try_emplace(p->attributes.get());
    if (fresh) order.push_back(p->attributes);
    TessellateForRays(*p, it->second);
  }
  for (const auto& a : order) {
    const TriangleMesh& m = meshes[a.get()];
    if (m.indices.empty()) continue;
    auto id = out->scene_.AddMesh(m, "ray-traced geometry");
    if (!id) return id.status();
    if (out->attributes_.size() <= *id) out->attributes_.resize(*id + 1);
    out->attributes_[*id] = a;
  }
  if (Status s = out->scene_.Commit(); !s.ok()) return s;
  out->buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return std::shared_ptr<const RayScene>(std::move(out));
}

}  // namespace shl::reyes
