#include "renderer/reyes/meshvertices.h"

#include <algorithm>
#include <string_view>
#include <vector>

#include "renderer/reyes/grid.h"
#include "renderer/reyes/patch.h"
#include "renderer/sl/builtins.h"

namespace shl::reyes {
namespace {

// Built-ins that need the running shader yet give each point a result
// from that point's values alone: space changes (uniform matrices), depth,
// and point-cloud / brick-map lookups (P, N and a radius per point; no
// filter over neighbours).
bool PointwiseStateCall(std::string_view name) {
  for (std::string_view ok : {"transform", "vtransform", "ntransform", "matrixfromto", "spacematrix", "depth",
                              "texture3d"})
    if (name == ok) return true;
  return false;
}

// Built-ins that run the light loop themselves: point by point when every
// light that reaches the grid shades point by point.
bool LightLoopCall(std::string_view name) {
  for (std::string_view ok : {"ambient", "diffuse", "specular", "phong"})
    if (name == ok) return true;
  return false;
}

// Whether b's program gives every point a result from that point's values
// alone: each call a pure built-in (math, which folds at compile time), a
// pointwise one of the above, bake3d or a plugin (RSL plugins see points,
// not grids), and light loops only where lightLoops says the lights that
// run in them are pointwise too (a light's illuminate or solar runs on the
// surface's grid; its own statements are always allowed in a light).
// Derivatives, area(), calculatenormal() and texture filters read
// neighbours, which a grid of vertices does not have.
bool ShadesPointwise(const ShaderBinding* b, bool vertexST, bool lightLoops) {
  if (!b || !b->program) return true;
  const sl::Program& p = *b->program;
  // A shared point takes these from the first face on it, while each face
  // has its own (its own corner's u, v, its patch's derivatives, its
  // normal; s, t are u, v unless the mesh gives them per vertex).
  for (size_t k = 0; k < p.regs.size(); ++k) {
    const sl::Reg& r = p.regs[k];
    if (r.kind != sl::RegKind::Global) continue;
    if (!(r.name == "Ng" || r.name == "dPdu" || r.name == "dPdv" || r.name == "u" || r.name == "v" || r.name == "du" ||
          r.name == "dv" || (!vertexST && (r.name == "s" || r.name == "t"))))
      continue;
    for (const sl::Instr& in : p.code)
      if (sl::NamesRegister(p, in, int32_t(k))) return false;
  }
  const bool light = p.shaderType == "light";
  for (const sl::Instr& in : p.code) {
    if (in.op == sl::Op::IllumBegin && !lightLoops) return false;
    if ((in.op == sl::Op::Illuminate || in.op == sl::Op::Solar) && !light) return false;
  }
  for (const std::string& key : p.calls) {
    if (key.rfind("plugin:", 0) == 0 || key.rfind("bake3d(", 0) == 0) continue;
    const std::string_view name = std::string_view(key).substr(0, key.find('('));
    if (PointwiseStateCall(name) || (lightLoops && LightLoopCall(name))) continue;
    const sl::Builtin* builtin = sl::FindBuiltin(key);
    if (!builtin || !(builtin->flags & sl::kPure)) return false;
  }
  return true;
}

}  // namespace

bool LightsShadePointwise(const std::vector<Light>& lights, const std::vector<int>& on) {
  for (int index : on) {
    if (index < 0 || size_t(index) >= lights.size()) return false;
    const Light& light = lights[size_t(index)];
    // An area light samples its own geometry per shaded point (area.h).
    if (light.area) return false;
    // s, t of a light are the surface's: only per-vertex ones are shared.
    if (!ShadesPointwise(&light.shader, false, true)) return false;
  }
  return true;
}

bool MeshSharesVertices(const PolygonMeshData& mesh, const Attributes& a) {
  if (!mesh.hiderNull || a.displacement) return false;
  // The values of a mesh point must be the same in every face on it: per
  // vertex (or constant), and the shading normal too (a face's own normal
  // differs from its neighbours').
  bool vertexN = false, vertexS = false, vertexT = false;
  for (const ri::Param& p : mesh.params) {
    if (p.floats.empty() || ri::IsStringType(p.decl.type)) continue;
    const ri::StorageClass c = p.decl.storage;
    if (c != ri::StorageClass::Constant && c != ri::StorageClass::Vertex && c != ri::StorageClass::Varying)
      return false;
    if (p.name == "N" && c != ri::StorageClass::Constant) vertexN = true;
    if (p.name == "st" || p.name == "s") vertexS = true;
    if (p.name == "st" || p.name == "t") vertexT = true;
  }
  if (!vertexN) return false;
  const bool vertexST = vertexS && vertexT;
  const bool lights = mesh.lightsPointwise;
  bool ok = ShadesPointwise(a.surface.get(), vertexST, lights) && ShadesPointwise(a.atmosphere.get(), vertexST, lights);
  if (a.surfaceGroup)
    for (const auto& layer : a.surfaceGroup->layers) ok = ok && ShadesPointwise(layer.get(), vertexST, lights);
  return ok;
}

void DiceMeshVertices(const PolygonMeshData& mesh, int lo, int hi, const Primitive& range, const Camera& camera,
                      Grid& g) {
  const int faces = hi - lo;
  auto pointOf = [&](const FacePatch& fp, int c) { return mesh.vertices[size_t(fp.base + fp.local[c])]; };
  // First pass: the distinct points, numbered in order of first use
  // (slotOf: the number of each mesh point, -1 for none yet; kept per
  // thread and reset after each grid, cheaper than a hash map per grid).
  thread_local std::vector<int> slotOf;
  std::vector<int> distinct;
  distinct.reserve(size_t(faces) * 2);
  g.micropolygons.clear();
  g.micropolygons.reserve(size_t(faces) * 4);
  for (int f = lo; f < hi; ++f) {
    const FacePatch& fp = mesh.patches[size_t(f)];
    for (int c = 0; c < 4; ++c) {
      const int point = pointOf(fp, c);
      if (size_t(point) >= slotOf.size()) slotOf.resize(size_t(point) + 1, -1);
      int& k = slotOf[size_t(point)];
      if (k < 0) k = int(distinct.size()), distinct.push_back(point);
      g.micropolygons.push_back(k);
    }
  }
  for (int point : distinct) slotOf[size_t(point)] = -1;
  const int n = int(distinct.size());
  g.Resize(n, 1);
  g.attributes = range.attributes.get();
  // Then each point's values from one face corner on it (a corner diced
  // as a 2 x 2 grid of the face's patch: index c is corner c). P, N and the
  // vertex variables are the mesh's own at every corner on the point, to
  // the bit (a patch evaluated at its corners); what differs per face (u,
  // v, Ng, derivatives) no pointwise shader reads. So the faces diced are
  // a cover: first those whose corners are all new, then those with any
  // point still missing -- about half the faces of a triangle mesh, where
  // dicing every face with a new corner diced nearly all.
  std::vector<uint8_t> filled(size_t(n), 0);
  BilinearPatch patch;
  patch.attributes = range.attributes;
  patch.cameraFromObject = range.cameraFromObject;
  Grid face;
  bool first = true;
  for (int pass = 0; pass < 2; ++pass) {
    for (int f = 0; f < faces; ++f) {
      const int* corners = &g.micropolygons[size_t(f) * 4];
      const auto isFilled = [&](int k) { return filled[size_t(k)] != 0; };
      if (pass == 0 ? std::any_of(corners, corners + 4, isFilled) : std::all_of(corners, corners + 4, isFilled))
        continue;
      SetFacePatch(mesh.params, mesh.vertices, mesh.patches[size_t(lo + f)], patch);
      patch.Dice(2, 2, camera, face);
      if (first) {
        g.du = face.du, g.dv = face.dv;
        for (const GridVar& fv : face.vars)
          g.vars.push_back(
              fv.varying ? GridVar{fv.name, fv.comps, true, std::vector<float>(size_t(n) * size_t(fv.comps))} : fv);
        first = false;
      }
      auto copy = [](std::vector<float>& to, const std::vector<float>& from, int comps, int fromIndex, int toIndex) {
        std::copy_n(from.begin() + long(fromIndex) * comps, comps, to.begin() + long(toIndex) * comps);
      };
      for (int c = 0; c < 4; ++c) {
        const int k = corners[c];
        if (filled[size_t(k)]) continue;
        filled[size_t(k)] = 1;
        for (auto m : {&Grid::P, &Grid::N, &Grid::Ng, &Grid::I, &Grid::dPdu, &Grid::dPdv, &Grid::Cs, &Grid::Os})
          copy(g.*m, face.*m, 3, c, k);
        for (auto m : {&Grid::s, &Grid::t, &Grid::u, &Grid::v}) copy(g.*m, face.*m, 1, c, k);
        for (size_t q = 0; q < face.vars.size() && q < g.vars.size(); ++q) {
          const GridVar& from = face.vars[q];
          GridVar& to = g.vars[q];
          if (from.varying && to.varying && from.name == to.name && from.comps == to.comps)
            copy(to.values, from.values, from.comps, c, k);
        }
      }
    }
  }
}

}  // namespace shl::reyes
