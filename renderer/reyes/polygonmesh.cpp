#include "renderer/reyes/polygonmesh.h"

#include <algorithm>
#include <cmath>

#include "renderer/reyes/bucketing.h"
#include "renderer/reyes/patch.h"

namespace shl::reyes {
namespace {

// --- meshspeed: a face joins a grid of faces when its sides are at most this
// many micropolygon sides on screen (and its area at most one
// micropolygon's): it would dice into one or two micropolygons of its own.
constexpr double kFaceSide = 2;
// Rows of the grid of faces per face: the face's two, and one beyond it.
constexpr int kRowsPerFace = 3;

// Whether a shader may run on a grid of faces: it bakes nothing (bake3d
// would take the rows beyond the faces and the cells between them for
// micropolygons) and calls no plugin (which might do the same).
bool ShadesFacesTogether(const std::shared_ptr<const ShaderBinding>& b) {
  if (!b || !b->program) return true;
  for (const std::string& call : b->program->calls)
    if (call.find('(') == std::string::npos || call.rfind("bake3d(", 0) == 0) return false;
  return true;
}

PolygonMeshData::FloatBox ToFloat(const Box& b) {
  PolygonMeshData::FloatBox f;
  for (int k = 0; k < 3; ++k) {
    if (b.Empty()) {
      f.lo[k] = INFINITY, f.hi[k] = -INFINITY;
      continue;
    }
    // Rounded outwards: a range's bound holds its patches' whatever the rounding.
    f.lo[k] = std::nextafter(float(b.lo[k]), -INFINITY);
    f.hi[k] = std::nextafter(float(b.hi[k]), INFINITY);
  }
  return f;
}

Box FromFloat(const PolygonMeshData::FloatBox& f) {
  Box b;
  if (f.lo[0] > f.hi[0]) return b;
  b.lo = DVec3(f.lo[0], f.lo[1], f.lo[2]), b.hi = DVec3(f.hi[0], f.hi[1], f.hi[2]);
  return b;
}

}  // namespace

// The box of the patch's camera-space corners, which holds the patch (a
// bilinear patch lies in the hull of its corners).
Box PolygonMesh::PatchBound(int i) const {
  const FacePatch& fp = mesh->patches[size_t(i)];
  const std::vector<float>& P = mesh->params.Find("P")->floats;
  Box b;
  for (int c = 0; c < 4; ++c) {
    const float* p = &P[size_t(mesh->vertices[size_t(fp.base + fp.local[c])]) * 3];
    b.Add(cameraFromObject.Point(DVec3(p[0], p[1], p[2])));
  }
  return b;
}

Box PolygonMesh::BuildBounds(int a, int b) const {
  if (b - a == 1) return PatchBound(a);
  const int mid = a + (b - a) / 2;
  Box box = BuildBounds(a, mid);
  const Box right = BuildBounds(mid, b);
  if (!right.Empty()) box.Add(right.lo), box.Add(right.hi);
  mesh->bounds[size_t(mid)] = ToFloat(box);
  return box;
}

Box PolygonMesh::CameraBound() const {
  if (hi - lo < 1) return Box{};
  // Every range of a mesh has its root's transform: the first bound of the
  // frame builds the table for all of them.
  std::call_once(mesh->boundsOnce, [&] {
    mesh->bounds.resize(mesh->patches.size());
    if (!mesh->patches.empty()) BuildBounds(0, int(mesh->patches.size()));
  });
  if (hi - lo == 1) return PatchBound(lo);
  return FromFloat(mesh->bounds[size_t(lo + (hi - lo) / 2)]);
}

void PolygonMesh::Split(bool, std::vector<std::unique_ptr<Primitive>>& out) const {
  auto inherit = [&](Primitive& child) {
    child.attributes = attributes;
    child.cameraFromObject = cameraFromObject;
    child.eyeSplits = eyeSplits;
    child.frameIndex = frameIndex;
    child.motion = motion;
  };
  if (hi - lo == 1) {
    std::unique_ptr<BilinearPatch> patch = MakeFacePatch(mesh->params, mesh->vertices, mesh->patches[size_t(lo)]);
    inherit(*patch);
    out.push_back(std::move(patch));
    return;
  }
  const int mid = lo + (hi - lo) / 2;
  for (int half = 0; half < 2; ++half) {
    auto range = std::make_unique<PolygonMesh>();
    inherit(*range);
    range->mesh = mesh;
    range->lo = half ? mid : lo;
    range->hi = half ? hi : mid;
    out.push_back(std::move(range));
  }
}

// --- meshspeed: grids of faces ------------------------------------------

bool PolygonMesh::Groupable() const {
  std::call_once(mesh->groupOnce, [&] {
    bool ok = true;
    // Uniform variables differ per face and would have to become varying.
    for (const ri::Param& p : mesh->params) {
      if (p.decl.storage != ri::StorageClass::Uniform || p.floats.empty()) continue;
      if (ri::IsStringType(p.decl.type) || ri::IsIntType(p.decl.type)) continue;
      static const char* const kPerPoint[] = {"Cs", "Os", "N", "s", "t", "st"};
      if (std::none_of(std::begin(kPerPoint), std::end(kPerPoint), [&](const char* n) { return p.name == n; }))
        ok = false;
    }
    const Attributes& a = *attributes;
    ok = ok && ShadesFacesTogether(a.surface) && ShadesFacesTogether(a.displacement) &&
         ShadesFacesTogether(a.atmosphere);
    if (a.surfaceGroup)
      for (const auto& layer : a.surfaceGroup->layers) ok = ok && ShadesFacesTogether(layer);
    mesh->groupable = ok;
  });
  return mesh->groupable;
}

bool PolygonMesh::SetDiceRate(const Camera& camera, double microSide, int gridSize) {
  diceFaces_ = false;
  if (motion || hi - lo < 2 || hi - lo > gridSize || !Groupable()) return false;
  const std::vector<float>& P = mesh->params.Find("P")->floats;
  const double maxSide2 = kFaceSide * kFaceSide * microSide * microSide, maxArea = microSide * microSide;
  for (int i = lo; i < hi; ++i) {
    const FacePatch& fp = mesh->patches[size_t(i)];
    double x[4], y[4];
    for (int c = 0; c < 4; ++c) {
      const float* p = &P[size_t(mesh->vertices[size_t(fp.base + fp.local[c])]) * 3];
      const DVec3 q = cameraFromObject.Point(DVec3(p[0], p[1], p[2]));
      if (camera.perspective && !(q.z > kEyePlane)) return false;
      const DVec3 r = camera.ToRaster(q);
      x[c] = r.x, y[c] = r.y;
    }
    // Sides of the patch (corners u-major: 0-1 and 2-3 along u, 0-2 and 1-3 along v).
    static constexpr int kSides[4][2] = {{0, 1}, {2, 3}, {0, 2}, {1, 3}};
    for (const auto& e : kSides) {
      const double dx = x[e[1]] - x[e[0]], dy = y[e[1]] - y[e[0]];
      if (!(dx * dx + dy * dy <= maxSide2)) return false;
    }
    // Half the cross product of the diagonals: the quadrilateral's (or the triangle's) area.
    const double area = 0.5 * std::abs((x[3] - x[0]) * (y[2] - y[1]) - (y[3] - y[0]) * (x[2] - x[1]));
    if (!(area <= maxArea)) return false;
  }
  diceFaces_ = true;
  return true;
}

bool PolygonMesh::DiceSize(int, int* nu, int* nv, bool* splitU) const {
  if (!diceFaces_) return *splitU = true, false;
  // One micropolygon per face (the hider counts nu * nv).
  *nu = hi - lo, *nv = 1;
  return true;
}

// The shading layout: two columns, kRowsPerFace rows per face (v = 0 and 1
// its corners, v = 2 its bilinear extension), faces one above the other.
void PolygonMesh::Dice(int, int, const Camera& camera, Grid& g) const {
  const int faces = hi - lo;
  constexpr size_t kPoints = 2 * kRowsPerFace;
  g.Resize(2, kRowsPerFace * faces);
  g.attributes = attributes.get();
  BilinearPatch patch;
  patch.attributes = attributes;
  patch.cameraFromObject = cameraFromObject;
  patch.v1 = kRowsPerFace - 1;
  Grid face;
  auto copy = [&](std::vector<float>& to, const std::vector<float>& from, size_t f) {
    const size_t comps = from.size() / kPoints;
    std::copy(from.begin(), from.end(), to.begin() + long(f * kPoints * comps));
  };
  for (int f = 0; f < faces; ++f) {
    SetFacePatch(mesh->params, mesh->vertices, mesh->patches[size_t(lo + f)], patch);
    patch.Dice(2, kRowsPerFace, camera, face);
    for (auto m : {&Grid::P, &Grid::N, &Grid::Ng, &Grid::I, &Grid::dPdu, &Grid::dPdv, &Grid::s, &Grid::t, &Grid::u,
                   &Grid::v, &Grid::Cs, &Grid::Os})
      copy(g.*m, face.*m, size_t(f));
    if (f == 0) {
      g.du = face.du, g.dv = face.dv;
      for (const GridVar& fv : face.vars)
        g.vars.push_back(fv.varying ? GridVar{fv.name, fv.comps, true, std::vector<float>(g.P.size() / 3 * size_t(fv.comps))}
                                    : fv);
    }
    // Every face has the mesh's variables, in the order of its parameters
    // (a face whose values are missing keeps zeros).
    for (size_t k = 0; k < face.vars.size() && k < g.vars.size(); ++k) {
      const GridVar &from = face.vars[k];
      GridVar& to = g.vars[k];
      if (from.varying && to.varying && from.name == to.name && from.comps == to.comps) copy(to.values, from.values, size_t(f));
    }
  }
}

// The sampling layout: each face's extra row becomes the row (the next
// face's corner (1, 0), this face's corner (0, 1)), which makes both cells
// between the two faces degenerate (each of their triangles has two equal
// corners, so no sample is inside), and the last one is dropped.
void PolygonMesh::Stitch(Grid& g) const {
  const int faces = hi - lo;
  if (!diceFaces_ || g.nu != 2 || g.nv != kRowsPerFace * faces) return;
  const size_t n = size_t(g.Size());
  auto fix = [&](std::vector<float>& a) {
    if (a.empty() || a.size() % n) return;
    const size_t comps = a.size() / n;
    auto point = [&](size_t i, size_t j) { return a.begin() + long((j * 2 + i) * comps); };
    for (int f = 0; f + 1 < faces; ++f) {
      const size_t row = size_t(f) * kRowsPerFace + 2;
      std::copy_n(point(1, row + 1), comps, point(0, row));
      std::copy_n(point(0, row - 1), comps, point(1, row));
    }
    a.resize((n - 2) * comps);
  };
  for (auto m : {&Grid::P, &Grid::N, &Grid::Ng, &Grid::I, &Grid::dPdu, &Grid::dPdv, &Grid::s, &Grid::t, &Grid::u,
                 &Grid::v, &Grid::Cs, &Grid::Os, &Grid::Ci, &Grid::Oi, &Grid::aov})
    fix(g.*m);
  for (GridVar& var : g.vars)
    if (var.varying) fix(var.values);
  for (std::vector<float>& key : g.motionP) fix(key);
  g.nv -= 1;
}

}  // namespace shl::reyes
