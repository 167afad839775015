#include "renderer/reyes/polygon.h"

#include "renderer/reyes/patch.h"

namespace shl::reyes {

int PolygonPatches(const ri::ParamList& params, ri::Ints nVertices, ri::Ints vertices,
                   std::vector<std::unique_ptr<ParametricSurface>>& out) {
  const ri::Param* P = params.Find("P");
  if (!P) return int(nVertices.size());
  const size_t nPoints = P->floats.size() / 3;
  int skipped = 0;
  size_t base = 0;  // first face-vertex of the face
  for (size_t face = 0; face < nVertices.size(); ++face) {
    const int n = nVertices[face];
    bool ok = n >= 3 && base + size_t(n) <= vertices.size();
    for (int k = 0; ok && k < n; ++k)
      if (vertices[base + size_t(k)] < 0 || size_t(vertices[base + size_t(k)]) >= nPoints) ok = false;
    if (!ok) {
      ++skipped;
      base += size_t(std::max(n, 0));
      continue;
    }
    // Corners of each patch as positions within the face: a quad maps
    // (0,0),(1,0),(0,1),(1,1) to vertices 0,1,3,2; a fan triangle to 0,k,k+1,k+1.
    auto emit = [&](const int local[4]) {
      auto patch = std::make_unique<BilinearPatch>();
      int vert[4], faceVert[4];
      for (int c = 0; c < 4; ++c) {
        vert[c] = vertices[base + size_t(local[c])];
        faceVert[c] = int(base) + local[c];
        const float* p = &P->floats[size_t(vert[c]) * 3];
        patch->corner[c] = DVec3(p[0], p[1], p[2]);
      }
      patch->vars = std::make_shared<const std::vector<PrimVar>>(
          PrimVarsFromParams(params, vert, int(face), faceVert));
      out.push_back(std::move(patch));
    };
    if (n == 4) {
      const int local[4] = {0, 1, 3, 2};
      emit(local);
    } else {
      for (int k = 1; k + 1 < n; ++k) {
        const int local[4] = {0, k, k + 1, k + 1};
        emit(local);
      }
    }
    base += size_t(n);
  }
  return skipped;
}

}  // namespace shl::reyes
