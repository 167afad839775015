#include "renderer/reyes/rayscene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "renderer/reyes/arealight.h"
#include "renderer/reyes/displacement.h"
#include "renderer/reyes/motion.h"
#include "renderer/reyes/rayinstances.h"
#include "renderer/reyes/shading.h"
#include "renderer/reyes/traceshadeops.h"

namespace shl::reyes {

namespace {

// The value of `Attribute "visibility"` kind as given: 1 or 0 (or PRMan 12's
// "string transmission": "transparent" 0, else 1), -1 when not given.
int VisibilityGiven(const Attributes& a, const char* kind) {
  auto it = a.userAttributes.find(kind);
  if (it == a.userAttributes.end()) return -1;
  const QueryValue& v = it->second;
  if (!v.f.empty()) return v.f[0] != 0;
  if (!v.s.empty()) return !v.s[0].empty() && v.s[0] != "transparent";
  return -1;
}

const std::string* StringAttribute(const Attributes& a, const char* name) {
  auto it = a.userAttributes.find(name);
  return it == a.userAttributes.end() || it->second.s.empty() ? nullptr : &it->second.s[0];
}

}  // namespace

uint32_t RayKindsOf(const Attributes& a) {
  const int trace = VisibilityGiven(a, "visibility:trace");
  uint32_t kinds = 0;
  const std::pair<const char*, RayKind> named[] = {{"visibility:transmission", RayKind::Transmission},
                                                   {"visibility:diffuse", RayKind::Diffuse},
                                                   {"visibility:specular", RayKind::Specular}};
  for (const auto& [name, kind] : named) {
    const int given = VisibilityGiven(a, name);
    if (given == 1 || (given < 0 && trace == 1)) kinds |= MaskOf(kind);
  }
  return kinds;
}

TransmissionHit TransmissionHitOf(const Attributes& a) {
  if (const std::string* t = StringAttribute(a, "visibility:transmission")) {
    if (*t == "opaque") return TransmissionHit::Opaque;
    if (*t == "Os") return TransmissionHit::Primitive;
    if (*t == "shader") return TransmissionHit::Shader;
  }
  if (const std::string* m = StringAttribute(a, "shade:transmissionhitmode"); m && *m == "primitive")
    return TransmissionHit::Primitive;
  return TransmissionHit::Shader;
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

// A program whose tracing calls may shade their hits: trace(),
// indirectdiffuse(), transmission(), or a gather loop with a "surface:"
// output (its option names are string constants). Ray-traced shadow() is
// FrameTracesShadows'.
bool ProgramShadesHits(const sl::Program* p) {
  if (!p) return false;
  for (const std::string& call : p->calls)
    for (const char* name : {"indirectdiffuse(", "trace(", "transmission("})
      if (call.rfind(name, 0) == 0) return true;
  bool gathers = false;
  for (const sl::Instr& in : p->code) gathers |= in.op == sl::Op::GatherBegin;
  if (!gathers) return false;
  for (const sl::Reg& r : p->regs)
    for (const std::string& c : r.sinit)
      if (c.rfind("surface:", 0) == 0) return true;
  return false;
}

bool BindingShadesHits(const std::shared_ptr<const ShaderBinding>& b) { return b && ProgramShadesHits(b->program.get()); }

}  // namespace

bool FrameShadesHits(const std::vector<std::unique_ptr<Primitive>>& prims, const std::vector<Light>& lights) {
  if (FrameTracesShadows(prims, lights)) return true;  // transmission hits run shaders
  for (const Light& l : lights)
    if (ProgramShadesHits(l.shader.program.get())) return true;
  const Attributes* last = nullptr;
  for (const auto& p : prims) {
    const Attributes* a = p->attributes.get();
    if (!a || a == last) continue;
    last = a;
    if (BindingShadesHits(a->surface) || BindingShadesHits(a->displacement) || BindingShadesHits(a->atmosphere))
      return true;
  }
  return false;
}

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

void ForEachRayLattice(const Primitive& root, const std::function<void(const RayLattice&)>& visit,
                       const Xform* spaceFromObject) {
  const auto* s = dynamic_cast<const ParametricSurface*>(&root);
  if (!s) {
    // Not a parametric surface (a polygon mesh's range of faces): split
    // until the pieces are.
    std::vector<std::unique_ptr<Primitive>> pieces;
    root.Split(true, pieces);
    for (const auto& piece : pieces) ForEachRayLattice(*piece, visit, spaceFromObject);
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
      const DVec3 p = (spaceFromObject ? *spaceFromObject : root.cameraFromObject).Point(s->Eval(u, v));
      // NaN or infinite points: the primitive is left out.
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return;
      lattice.points.push_back(Vec3(p));
    }
  const Attributes& at = *root.attributes;
  lattice.flip = (!at.absoluteOrientation && root.cameraFromObject.Det3() < 0) != at.reverseOrientation;
  lattice.surface = s;
  visit(lattice);
}

namespace {

// The two triangles of each cell of a lattice whose first point is base.
// Wound so that (v1 - v0) x (v2 - v0) is the side the surface's Ng points
// to (dPdu x dPdv, flipped as Dice flips it), for "hitsides".
void AppendLatticeTriangles(const RayLattice& lattice, uint32_t base, std::vector<uint32_t>& indices) {
  const int cells = lattice.cells, k = cells + 1;
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      const uint32_t a = base + uint32_t(j * k + i), b = a + 1, c = a + uint32_t(k), d = c + 1;
      // Zero-area triangles (a triangle's patch has a collapsed edge, a
      // sphere's pole) are left out: Embree, not in robust mode, reports
      // hits on them along the edge they lie on (a seam of false
      // occlusion). Zero to rounding: the collapsed edge of a lattice
      // taken to another space (an instance's) is a rounding error long.
      const auto P = [&](uint32_t q) { return lattice.points[q - base]; };
      const auto add = [&](uint32_t x, uint32_t y, uint32_t z) {
        const Vec3 e1 = P(y) - P(x), e2 = P(z) - P(x);
        const float scale = std::max(glm::dot(e1, e1), glm::dot(e2, e2));
        if (glm::length(glm::cross(e1, e2)) > 1e-9f * scale) indices.insert(indices.end(), {x, y, z});
      };
      if (lattice.flip) add(a, d, b), add(a, c, d);
      else add(a, b, d), add(a, d, c);
    }
}

// --- raykinds: the kHitValues of each point of grid g (u, v, s, t, dPdu,
// dPdv), its vectors taken to another space by spaceFromCamera (null: kept
// in camera space), appended to out.
void AppendGridParameters(const Grid& g, const Xform* spaceFromCamera, std::vector<float>& out) {
  for (size_t i = 0; i < g.u.size(); ++i) {
    DVec3 du(g.dPdu[3 * i], g.dPdu[3 * i + 1], g.dPdu[3 * i + 2]), dv(g.dPdv[3 * i], g.dPdv[3 * i + 1], g.dPdv[3 * i + 2]);
    if (spaceFromCamera) du = spaceFromCamera->Vector(du), dv = spaceFromCamera->Vector(dv);
    out.insert(out.end(), {g.u[i], g.v[i], g.s[i], g.t[i], float(du.x), float(du.y), float(du.z), float(dv.x),
                           float(dv.y), float(dv.z)});
  }
}

// The parameters of a lattice's points: its piece diced on the lattice
// (the same parameters, in the same order), as the camera's grids are.
void AppendLatticeParameters(const RayLattice& l, const Camera& camera, const Xform* spaceFromCamera,
                             std::vector<float>& out) {
  thread_local Grid g;  // reused: polygon faces are many one-cell lattices
  l.surface->Dice(l.cells + 1, l.cells + 1, camera, g);
  AppendGridParameters(g, spaceFromCamera, out);
}

}  // namespace

void TessellateForRays(const Primitive& root, TriangleMesh& mesh, const Xform* spaceFromObject,
                       std::vector<float>* parameters, const Camera* camera) {
  ForEachRayLattice(
      root,
      [&](const RayLattice& lattice) {
        const uint32_t base = uint32_t(mesh.positions.size());
        mesh.positions.insert(mesh.positions.end(), lattice.points.begin(), lattice.points.end());
        AppendLatticeTriangles(lattice, base, mesh.indices);
        if (parameters && camera) {
          if (!spaceFromObject) {
            AppendLatticeParameters(lattice, *camera, nullptr, *parameters);
          } else {
            const Xform spaceFromCamera = lattice.surface->cameraFromObject.Inverse().Then(*spaceFromObject);
            AppendLatticeParameters(lattice, *camera, &spaceFromCamera, *parameters);
          }
        }
      },
      spaceFromObject);
}

namespace {

// The motion keys' camera-space lattice points of one piece: key k's points
// (the moved transform of the piece's own points, or of the deformed shape's
// points at the same parameters).
std::vector<std::vector<Vec3>> KeyPoints(const MotionKeys& m, const RayLattice& l) {
  std::vector<std::vector<Vec3>> keys(m.times.size());
  const int k1 = l.cells + 1;
  for (size_t k = 0; k < m.times.size(); ++k) {
    const ParametricSurface* shape = k < m.shapes.size() ? m.shapes[k].get() : nullptr;
    keys[k].resize(l.points.size());
    for (int j = 0; j < k1; ++j)
      for (int i = 0; i < k1; ++i) {
        const size_t idx = size_t(j) * size_t(k1) + size_t(i);
        DVec3 p(l.points[idx]);
        if (shape && k > 0) {
          const ParametricSurface& s = *l.surface;
          const double u = s.u0 + (s.u1 - s.u0) * i / l.cells, v = s.v0 + (s.v1 - s.v0) * j / l.cells;
          p = shape->cameraFromObject.Point(shape->Eval(u, v));
        }
        keys[k][idx] = Vec3(k < m.moved.size() ? m.moved[k].Point(p) : p);
      }
  }
  return keys;
}

// Points at shutter time t, linear between the keys (held outside them).
Vec3 AtTime(const MotionKeys& m, const std::vector<std::vector<Vec3>>& keys, size_t idx, float t) {
  if (t <= m.times.front()) return keys.front()[idx];
  for (size_t k = 1; k < m.times.size(); ++k)
    if (t <= m.times[k]) {
      const float span = m.times[k] - m.times[k - 1], f = span > 0 ? (t - m.times[k - 1]) / span : 1.0f;
      return keys[k - 1][idx] + f * (keys[k][idx] - keys[k - 1][idx]);
    }
  return keys.back()[idx];
}

// The triangles of a moving primitive at kRayTimeSteps times equally spaced
// over the shutter.
constexpr int kRayTimeSteps = 9;
std::vector<TriangleMesh> MovingMesh(const Primitive& p, float open, float close, const Camera* camera,
                                     std::vector<float>* parameters) {
  std::vector<TriangleMesh> steps(kRayTimeSteps);
  bool finite = true;
  ForEachRayLattice(p, [&](const RayLattice& l) {
    const std::vector<std::vector<Vec3>> keys = KeyPoints(*p.motion, l);
    const uint32_t base = uint32_t(steps[0].positions.size());
    for (int s = 0; s < kRayTimeSteps; ++s) {
      const float t = open + (close - open) * float(s) / float(kRayTimeSteps - 1);
      for (size_t idx = 0; idx < l.points.size(); ++idx) {
        const Vec3 q = AtTime(*p.motion, keys, idx, t);
        finite = finite && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
        steps[size_t(s)].positions.push_back(q);
      }
    }
    AppendLatticeTriangles(l, base, steps[0].indices);
    if (parameters && camera) AppendLatticeParameters(l, *camera, nullptr, *parameters);  // at shutter open
  });
  if (!finite || steps[0].indices.empty()) return {};  // left out, as a static piece with NaN points is
  return steps;
}

bool TracesDisplaced(const Attributes& a) {
  if (!a.displacement || !a.displacement->program) return false;
  auto it = a.userAttributes.find("trace:displacements");
  return it != a.userAttributes.end() && !it->second.f.empty() && it->second.f[0] != 0;
}

// p's pieces diced and displaced (see RayDisplacement), appended to mesh;
// a piece whose displacement fails is appended undisplaced.
void TessellateDisplaced(const Primitive& p, const RayDisplacement& displace, TriangleMesh& mesh, int& errors,
                         std::string& firstError, std::vector<float>* parameters) {
  ForEachRayLattice(p, [&](const RayLattice& l) {
    RayLattice diced;
    diced.cells = kTraceCells, diced.flip = l.flip;
    Grid g;
    l.surface->Dice(kTraceCells + 1, kTraceCells + 1, *displace.camera, g);
    const DVec3 pad = DisplacementPad(*p.attributes, p.cameraFromObject);
    for (int c = 0; c < 3; ++c) g.displacementPad[c] = float(pad[c]);
    const Status s = DisplaceGrid(g, *displace.frame);
    bool finite = s.ok();
    for (size_t i = 0; finite && i + 2 < g.P.size(); i += 3) {
      const Vec3 q(g.P[i], g.P[i + 1], g.P[i + 2]);
      finite = std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
      diced.points.push_back(q);
    }
    if (!finite) {
      if (errors++ == 0) firstError = s.ok() ? "a displaced point is not finite" : s.message();
      diced = l;  // undisplaced
    }
    const uint32_t base = uint32_t(mesh.positions.size());
    mesh.positions.insert(mesh.positions.end(), diced.points.begin(), diced.points.end());
    AppendLatticeTriangles(diced, base, mesh.indices);
    if (parameters && finite) AppendGridParameters(g, nullptr, *parameters);
    else if (parameters) AppendLatticeParameters(l, *displace.camera, nullptr, *parameters);  // l's points
  });
}

}  // namespace

Expected<std::shared_ptr<const RayScene>> RayScene::Build(const std::vector<std::unique_ptr<Primitive>>& prims,
                                                          float shutterOpen, float shutterClose,
                                                          const RayDisplacement& displace) {
  const auto start = std::chrono::steady_clock::now();
  auto out = std::make_shared<RayScene>();
  if (displace.frame) out->space_ = TraceSpace::AlignedWith(displace.frame->cameraFromWorld);  // --- gather4
  std::map<const Attributes*, TriangleMesh> meshes;
  std::map<const Attributes*, std::vector<float>> parameters;  // --- raykinds: by mesh, when kept
  const Camera* camera = displace.hitParameters ? displace.camera : nullptr;
  std::vector<std::shared_ptr<const Attributes>> order;
  std::vector<const Primitive*> instanced;  // made by ObjectInstance: Embree instances
  // Geometry id g's attributes and parameters.
  auto record = [&](uint32_t g, const std::shared_ptr<const Attributes>& a, std::vector<float>* values,
                    std::vector<uint32_t> indices) {
    if (out->attributes_.size() <= g) out->attributes_.resize(g + 1);
    out->attributes_[g] = a;
    if (!values) return;
    if (out->parameters_.size() <= g) out->parameters_.resize(g + 1);
    auto kept = std::make_shared<RayParameters>();
    kept->indices = std::move(indices), kept->values = std::move(*values);
    kept->indices.shrink_to_fit(), kept->values.shrink_to_fit();  // grown by appending
    out->parameters_[g].parameters = std::move(kept);
  };
  for (const auto& p : prims) {
    const uint32_t kinds = p->attributes ? RayKindsOf(*p->attributes) : 0;
    if (kinds == 0) continue;
    const bool moving = p->motion && p->motion->times.size() >= 2 && shutterClose > shutterOpen;
    const bool displaced = displace.camera && displace.frame && TracesDisplaced(*p->attributes);
    if (p->rayInstance && !moving && !displaced) {
      instanced.push_back(p.get());
      continue;
    }
    if (moving) {
      // A moving primitive: its own motion-blurred mesh.
      std::vector<float> values;
      std::vector<TriangleMesh> steps = MovingMesh(*p, shutterOpen, shutterClose, camera, &values);
      if (steps.empty()) continue;
      for (TriangleMesh& step : steps) out->space_.FromCamera(step);
      auto id = out->scene_.AddMovingMesh(steps, "moving ray-traced geometry", kinds);
      if (!id) return id.status();
      out->moving = true;
      record(*id, p->attributes, camera ? &values : nullptr, steps[0].indices);
      continue;
    }
    auto [it, fresh] = meshes.try_emplace(p->attributes.get());
    if (fresh) order.push_back(p->attributes);
    std::vector<float>* values = camera ? &parameters[p->attributes.get()] : nullptr;
    if (displaced)
      TessellateDisplaced(*p, displace, it->second, out->displacementErrors, out->firstDisplacementError, values);
    else
      TessellateForRays(*p, it->second, nullptr, values, camera);
  }
  if (Status s = AddRayInstances(instanced, out->scene_, out->attributes_, out->instancing, out->space_,
                                 camera ? &out->parameters_ : nullptr, camera);
      !s.ok())
    return s;
  for (const auto& a : order) {
    TriangleMesh& m = meshes[a.get()];
    if (m.indices.empty()) continue;
    out->space_.FromCamera(m);
    auto id = out->scene_.AddMesh(m, "ray-traced geometry", RayKindsOf(*a));
    if (!id) return id.status();
    record(*id, a, camera ? &parameters[a.get()] : nullptr, std::move(m.indices));
  }
  if (Status s = out->scene_.Commit(); !s.ok()) return s;
  std::map<const Attributes*, std::shared_ptr<const Attributes>> undisplaced;  // one copy per attribute set
  for (const auto& a : out->attributes_) {
    out->transmissionHits_.push_back(a ? TransmissionHitOf(*a) : TransmissionHit::Opaque);
    if (out->transmissionHits_.back() != TransmissionHit::Opaque) out->anyTransmissive_ = true;
    std::shared_ptr<const Attributes> hit = a;
    if (a && a->displacement) {
      auto& copy = undisplaced[a.get()];
      if (!copy) {
        auto c = std::make_shared<Attributes>(*a);
        c->displacement.reset();
        copy = std::move(c);
      }
      hit = copy;
    }
    out->hitAttributes_.push_back(std::move(hit));
  }
  std::set<const RayParameters*> counted;  // instances share their prototype's
  for (const RayGeometryParameters& g : out->parameters_)
    if (g.parameters && counted.insert(g.parameters.get()).second)
      out->hitParameterBytes_ += int64_t(g.parameters->indices.size() * sizeof(uint32_t) +
                                         g.parameters->values.size() * sizeof(float));
  out->buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return std::shared_ptr<const RayScene>(std::move(out));
}

bool RayScene::HitParameters(const Hit& h, HitSurface& out) const {
  if (!h.Valid() || h.geometry >= parameters_.size() || !parameters_[h.geometry].parameters) return false;
  const RayGeometryParameters& g = parameters_[h.geometry];
  const RayParameters& p = *g.parameters;
  const size_t tri = h.primitive;
  if (3 * tri + 2 >= p.indices.size()) return false;
  // Embree's barycentrics: (1 - u - v) v0 + u v1 + v v2.
  const float w[3] = {1 - h.u - h.v, h.u, h.v};
  float x[kHitValues] = {};
  for (int c = 0; c < 3; ++c) {
    const size_t vertex = p.indices[3 * tri + size_t(c)];
    if ((vertex + 1) * kHitValues > p.values.size()) return false;
    const float* values = &p.values[vertex * kHitValues];
    for (int k = 0; k < kHitValues; ++k) x[k] += w[c] * values[k];
  }
  out.u = x[0], out.v = x[1], out.s = x[2], out.t = x[3];
  out.dPdu = Vec3(x[4], x[5], x[6]), out.dPdv = Vec3(x[7], x[8], x[9]);
  if (g.instanced) out.dPdu = g.cameraFromPrototype * out.dPdu, out.dPdv = g.cameraFromPrototype * out.dPdv;
  return true;
}

}  // namespace shl::reyes
