#include "renderer/reyes/polygon.h"

#include <algorithm>
#include <cmath>

#include "renderer/reyes/patch.h"
#include "renderer/reyes/triangulate.h"

namespace shl::reyes {

int PolygonPatches(const ri::ParamList& params, ri::Ints nVertices, ri::Ints vertices,
                   std::vector<std::unique_ptr<ParametricSurface>>& out) {
  const std::vector<int> ones(nVertices.size(), 1);
  return GeneralPolygonPatches(params, ones, nVertices, vertices, out);
}

int GeneralPolygonPatches(const ri::ParamList& params, ri::Ints nLoops, ri::Ints nVertices, ri::Ints vertices,
                          std::vector<std::unique_ptr<ParametricSurface>>& out) {
  const ri::Param* P = params.Find("P");
  if (!P) return int(nLoops.size());
  const size_t nPoints = P->floats.size() / 3;
  auto point = [&](int v) {
    const float* p = &P->floats[size_t(v) * 3];
    return DVec3(p[0], p[1], p[2]);
  };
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
    // Corners of each patch as positions within the face: a quad maps
    // (0,0),(1,0),(0,1),(1,1) to vertices 0,1,3,2; a triangle a,b,c to a,b,c,c.
    auto emit = [&](const int local[4]) {
      auto patch = std::make_unique<BilinearPatch>();
      int vert[4], faceVert[4];
      for (int c = 0; c < 4; ++c) {
        vert[c] = vertices[base + size_t(local[c])];
        faceVert[c] = int(base) + local[c];
        patch->corner[c] = point(vert[c]);
      }
      // Faces without variables (only "P", as in most big meshes) share
      // none: a shared empty vector per face would cost 48 bytes of a
      // million-face mesh's ~500 per face.
      std::vector<PrimVar> vars = PrimVarsFromParams(params, vert, int(face), faceVert);
      if (!vars.empty()) patch->vars = std::make_shared<const std::vector<PrimVar>>(std::move(vars));
      out.push_back(std::move(patch));
    };
    if (ok) {
      pts.clear();
      for (size_t k = 0; k < n; ++k) pts.push_back(point(vertices[base + k]));
      tris.clear();
      if (loops == 1 && n == 3) {  // the common case of big meshes, without the triangulator's set-up
        const DVec3 c = glm::cross(pts[1] - pts[0], pts[2] - pts[0]);
        const double e = std::max(glm::dot(pts[1] - pts[0], pts[1] - pts[0]), glm::dot(pts[2] - pts[0], pts[2] - pts[0]));
        ok = std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z) && glm::length(c) > 1e-12 * e;
        const int local[4] = {0, 1, 2, 2};
        if (ok) emit(local);
      } else if (loops == 1 && n == 4 && IsConvexQuad(pts.data())) {
        const int local[4] = {0, 1, 3, 2};
        emit(local);
      } else if (TriangulateLoops(pts, sizes, tris)) {
        for (const auto& t : tris) {
          const int local[4] = {t[0], t[1], t[2], t[2]};
          emit(local);
        }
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

}  // namespace shl::reyes
