#include "renderer/reyes/polygonmesh.h"

#include <algorithm>
#include <cmath>

#include "renderer/reyes/bucketing.h"
#include "renderer/reyes/meshvertices.h"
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

// The face's patch started from another corner (a triangle's three ways,
// a quadrilateral's two that keep its diagonal) so that its near edge
// (y0, y1) starts where the face before it ends (far edge x0, x1: mesh
// points): then Stitch needs no row between them. Unturned when no way fits.
FacePatch Turned(const FacePatch& fp, const std::vector<int>& vertices, int x0, int x1) {
  auto id = [&](const FacePatch& p, int c) { return vertices[size_t(p.base + p.local[c])]; };
  const bool triangle = fp.local[2] == fp.local[3];
  FacePatch turned = fp;
  for (int way = 0; way < (triangle ? 3 : 2); ++way) {
    if (triangle) {
      const int corner[3] = {fp.local[0], fp.local[1], fp.local[2]};
      for (int c = 0; c < 3; ++c) turned.local[c] = corner[(c + way) % 3];
      turned.local[3] = turned.local[2];
    } else if (way == 1) {  // (v0, v1, v3, v2) -> (v2, v3, v1, v0)
      turned.local[0] = fp.local[3], turned.local[1] = fp.local[2], turned.local[2] = fp.local[1],
      turned.local[3] = fp.local[0];
    }
    const int y0 = id(turned, 0), y1 = id(turned, 1);
    if (y1 == x0 || (x0 == x1 && y0 == x0) || (y0 == x0 && y1 == x1)) return turned;
  }
  return fp;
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
    child.shadingRateScale = shadingRateScale;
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
  // --- rendersh: a grid of vertices holds about half as many points as
  // faces (a triangle mesh's), so gridsize points take twice the faces; the
  // fewer ranges also shade fewer border points twice.
  const int maxFaces = SharesVertices() ? 2 * gridSize : gridSize;
  if (motion || hi - lo < 2 || hi - lo > maxFaces || !(SharesVertices() || Groupable())) return false;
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
  if (SharesVertices()) return DiceMeshVertices(*mesh, lo, hi, *this, camera, g);  // --- rendersh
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
  int far0 = -1, far1 = -1;  // the mesh points of the face before's far edge
  for (int f = 0; f < faces; ++f) {
    const FacePatch fp = Turned(mesh->patches[size_t(lo + f)], mesh->vertices, far0, far1);
    far0 = mesh->vertices[size_t(fp.base + fp.local[2])], far1 = mesh->vertices[size_t(fp.base + fp.local[3])];
    SetFacePatch(mesh->params, mesh->vertices, fp, patch);
    patch.Dice(2, kRowsPerFace, camera, face);
    for (auto m : {&Grid::P, &Grid::N, &Grid::Ng, &Grid::I, &Grid::dPdu, &Grid::dPdv, &Grid::s, &Grid::t, &Grid::u,
                   &Grid::v, &Grid::Cs, &Grid::Os})
      copy(g.*m, face.*m, size_t(f));
    if (f == 0) {
      g.du = face.du, g.dv = face.dv;
      for (const GridVar& fv : face.vars)
        g.vars.push_back(
            fv.varying ? GridVar{fv.name, fv.comps, true, std::vector<float>(g.P.size() / 3 * size_t(fv.comps))} : fv);
    }
    // Every face has the mesh's variables, in the order of its parameters
    // (a face whose values are missing keeps zeros).
    for (size_t k = 0; k < face.vars.size() && k < g.vars.size(); ++k) {
      const GridVar& from = face.vars[k];
      GridVar& to = g.vars[k];
      if (from.varying && to.varying && from.name == to.name && from.comps == to.comps)
        copy(to.values, from.values, size_t(f));
    }
  }
}

// The sampling layout: the faces' rows in order, and between two faces
// nothing when the cell from one face's far edge (x0, x1) to the next
// one's near edge (y0, y1) has no area already (y1 is x0, or the far edge
// is a triangle's apex that y0 is, or both edges are one: neighbouring
// faces often share those points), else the row (y1, x0), which makes both
// cells between them degenerate (each of their triangles has two equal corners,
// so no sample is inside). Decided on the shaded points, displacement included.
void PolygonMesh::Stitch(Grid& g) const {
  const int faces = hi - lo;
  if (!diceFaces_ || g.nu != 2 || g.nv != kRowsPerFace * faces || !g.micropolygons.empty()) return;
  const size_t n = size_t(g.Size());
  auto same = [&](size_t a, size_t b) {
    return g.P[a * 3] == g.P[b * 3] && g.P[a * 3 + 1] == g.P[b * 3 + 1] && g.P[a * 3 + 2] == g.P[b * 3 + 2];
  };
  std::vector<size_t> from;  // the shading point of each sampling point
  from.reserve(n);
  for (int f = 0; f < faces; ++f) {
    const size_t row = size_t(f) * kRowsPerFace, x0 = (row + 1) * 2, y0 = (row + kRowsPerFace) * 2;
    for (size_t k = 0; k < 4; ++k) from.push_back(row * 2 + k);
    if (f + 1 == faces || same(y0 + 1, x0) || (same(x0, x0 + 1) && same(y0, x0)) ||
        (same(y0, x0) && same(y0 + 1, x0 + 1)))
      continue;
    from.push_back(y0 + 1), from.push_back(x0);
  }
  auto gather = [&](std::vector<float>& a) {
    if (a.empty() || a.size() % n) return;
    const size_t comps = a.size() / n;
    std::vector<float> out(from.size() * comps);
    for (size_t i = 0; i < from.size(); ++i)
      std::copy_n(a.begin() + long(from[i] * comps), comps, out.begin() + long(i * comps));
    a.swap(out);
  };
  for (auto m : {&Grid::P, &Grid::N, &Grid::Ng, &Grid::I, &Grid::dPdu, &Grid::dPdv, &Grid::s, &Grid::t, &Grid::u,
                 &Grid::v, &Grid::Cs, &Grid::Os, &Grid::Ci, &Grid::Oi, &Grid::aov})
    gather(g.*m);
  for (GridVar& var : g.vars)
    if (var.varying) gather(var.values);
  for (std::vector<float>& key : g.motionP) gather(key);
  g.nv = int(from.size() / 2);
}

// --- rendersh: grids of the mesh's vertices ------------------------------

bool PolygonMesh::SharesVertices() const {
  std::call_once(mesh->sharesOnce, [&] { mesh->sharesVertices = MeshSharesVertices(*mesh, *attributes); });
  return mesh->sharesVertices;
}

}  // namespace shl::reyes
