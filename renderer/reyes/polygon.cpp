#include "renderer/reyes/polygon.h"

#include <algorithm>
#include <cmath>

#include "renderer/reyes/triangulate.h"

namespace shl::reyes {
namespace {

DVec3 PointOf(const ri::Param& P, int v) {
  const float* p = &P.floats[size_t(v) * 3];
  return DVec3(p[0], p[1], p[2]);
}

}  // namespace

bool TriangleHasArea(const DVec3& a, const DVec3& b, const DVec3& c) {
  const DVec3 n = glm::cross(b - a, c - a);
  const double e = std::max(glm::dot(b - a, b - a), glm::dot(c - a, c - a));
  return std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z) && glm::length(n) > 1e-12 * e;
}

int PolygonFacePatches(const ri::ParamList& params, ri::Ints nLoops, ri::Ints nVertices, ri::Ints vertices,
                       std::vector<FacePatch>& out) {
  const ri::Param* P = params.Find("P");
  if (!P) return int(nLoops.size());
  const size_t nPoints = P->floats.size() / 3;
  int skipped = 0;
  size_t loop = 0;  // first loop of the face
  size_t base = 0;  // first face-vertex of the face
  std::vector<DVec3> pts;
  std::vector<int> sizes;
  std::vector<std::array<int, 3>> tris;
  for (size_t face = 0; face < nLoops.size(); ++face) {
    const int loops = nLoops[face];
    bool counts = loops >= 1 && loop + size_t(loops) <= nVertices.size();
    size_t n = 0;  // face-vertices of the face
    sizes.clear();
    for (int l = 0; counts && l < loops; ++l) {
      const int s = nVertices[loop + size_t(l)];
      if (s < 0) counts = false;
      else n += size_t(s), sizes.push_back(s);
    }
    if (!counts) {
      // Bad counts end the mesh: nothing after them can be placed.
      skipped += int(nLoops.size() - face);
      break;
    }
    bool ok = sizes[0] >= 3 && base + n <= vertices.size();
    for (size_t k = 0; ok && k < n; ++k)
      if (vertices[base + k] < 0 || size_t(vertices[base + k]) >= nPoints) ok = false;
    auto emit = [&](int a, int b, int c, int d) { out.push_back(FacePatch{int(face), int(base), {a, b, c, d}}); };
    if (ok) {
      pts.clear();
      for (size_t k = 0; k < n; ++k) pts.push_back(PointOf(*P, vertices[base + k]));
      tris.clear();
      if (loops == 1 && n == 3) {  // the common case of big meshes, without the triangulator's set-up
        ok = TriangleHasArea(pts[0], pts[1], pts[2]);
        if (ok) emit(0, 1, 2, 2);
      } else if (loops == 1 && n == 4 && IsConvexQuad(pts.data())) {
        emit(0, 1, 3, 2);
      } else if (TriangulateLoops(pts, sizes, tris)) {
        for (const auto& t : tris) emit(t[0], t[1], t[2], t[2]);
      } else {
        ok = false;
      }
    }
    if (!ok) ++skipped;
    loop += size_t(loops);
    base += n;
  }
  return skipped;
}

std::unique_ptr<BilinearPatch> MakeFacePatch(const ri::ParamList& params, ri::Ints vertices, const FacePatch& fp) {
  auto patch = std::make_unique<BilinearPatch>();
  SetFacePatch(params, vertices, fp, *patch);
  return patch;
}

void SetFacePatch(const ri::ParamList& params, ri::Ints vertices, const FacePatch& fp, BilinearPatch& patch) {
  const ri::Param& P = *params.Find("P");
  int vert[4], faceVert[4];
  for (int c = 0; c < 4; ++c) {
    faceVert[c] = fp.base + fp.local[c];
    vert[c] = vertices[size_t(faceVert[c])];
    patch.corner[c] = PointOf(P, vert[c]);
  }
  // Faces without variables (only "P", as in most big meshes) share none:
  // a shared empty vector per face would cost 48 bytes of a million-face
  // mesh's ~500 per face.
  std::vector<PrimVar> vars = PrimVarsFromParams(params, vert, fp.face, faceVert);
  if (!vars.empty()) patch.vars = std::make_shared<const std::vector<PrimVar>>(std::move(vars));
  else patch.vars.reset();
}

int GeneralPolygonPatches(const ri::ParamList& params, ri::Ints nLoops, ri::Ints nVertices, ri::Ints vertices,
                          std::vector<std::unique_ptr<ParametricSurface>>& out) {
  std::vector<FacePatch> faces;
  const int skipped = PolygonFacePatches(params, nLoops, nVertices, vertices, faces);
  for (const FacePatch& fp : faces) out.push_back(MakeFacePatch(params, vertices, fp));
  return skipped;
}

}  // namespace shl::reyes
