// A mesh's face patches in spatial order (patchorder.h): the halves a mesh
// range splits into are compact pieces of the surface whatever the faces'
// order in the file, and the image does not depend on that order.
#include <algorithm>
#include <array>
#include <functional>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/reyes/patchorder.h"
#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

// A flat n x n grid of unit quads in the xz plane, each cut into two
// triangles, listed in a shuffled order (as a refined mesh lists its faces:
// neighbours far apart in the file).
struct Grid {
  int n;
  std::vector<float> P;
  std::vector<int> counts, vertices;
  explicit Grid(int n_, unsigned seed) : n(n_) {
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) P.insert(P.end(), {float(i), 0.f, float(j)});
    std::vector<std::array<int, 3>> tris;
    auto at = [&](int i, int j) { return j * (n + 1) + i; };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        tris.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
        tris.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
      }
    std::mt19937 rng(seed);
    std::shuffle(tris.begin(), tris.end(), rng);
    for (const auto& t : tris) counts.push_back(3), vertices.insert(vertices.end(), t.begin(), t.end());
  }
  ri::ParamList Params() const {
    ri::ParamList params;
    ri::Param& p = params.Add("P", ri::Declaration{ri::StorageClass::Vertex, ri::ParamType::Point, 1});
    p.floats = P;
    return params;
  }
  std::string Rib() const {
    std::string s = "PointsPolygons [";
    for (int c : counts) s += std::to_string(c) + " ";
    s += "] [";
    for (int v : vertices) s += std::to_string(v) + " ";
    s += "] \"P\" [";
    char buf[64];
    for (size_t k = 0; k < P.size(); k += 3) std::snprintf(buf, sizeof buf, "%g %g %g ", P[k], P[k + 1], P[k + 2]), s += buf;
    return s + "]\n";
  }
};

// The summed xz areas of the bounds of the ranges a mesh of `patches`
// splits into at depth `levels` (2^levels ranges, halves as PolygonMesh
// splits them).
double RangeBoundsArea(const std::vector<FacePatch>& patches, const Grid& g, int levels) {
  double sum = 0;
  std::function<void(int, int, int)> walk = [&](int lo, int hi, int depth) {
    if (depth == levels || hi - lo < 2) {
      float x0 = 1e30f, x1 = -1e30f, z0 = 1e30f, z1 = -1e30f;
      for (int i = lo; i < hi; ++i)
        for (int c = 0; c < 3; ++c) {
          const int v = g.vertices[size_t(patches[size_t(i)].base + patches[size_t(i)].local[c])];
          x0 = std::min(x0, g.P[size_t(v) * 3]), x1 = std::max(x1, g.P[size_t(v) * 3]);
          z0 = std::min(z0, g.P[size_t(v) * 3 + 2]), z1 = std::max(z1, g.P[size_t(v) * 3 + 2]);
        }
      sum += double(x1 - x0) * (z1 - z0);
      return;
    }
    const int mid = lo + (hi - lo) / 2;
    walk(lo, mid, depth + 1), walk(mid, hi, depth + 1);
  };
  walk(0, int(patches.size()), 0);
  return sum;
}

TEST(PatchOrder, MakesTheHalvesOfAShuffledMeshCompact) {
  const Grid g(32, 1);
  const ri::ParamList params = g.Params();
  std::vector<FacePatch> patches;
  ASSERT_EQ(PolygonFacePatches(params, std::vector<int>(g.counts.size(), 1), g.counts, g.vertices, patches), 0);
  const double area = double(g.n) * g.n;
  // 64 ranges of 32 triangles: in file order each spans almost the whole grid.
  EXPECT_GT(RangeBoundsArea(patches, g, 6), 40 * area);
  std::vector<FacePatch> sorted = patches;
  SortPatchesSpatially(params, g.vertices, sorted);
  // Every face once.
  std::vector<int> faces;
  for (const FacePatch& p : sorted) faces.push_back(p.face);
  std::sort(faces.begin(), faces.end());
  for (size_t i = 0; i < faces.size(); ++i) ASSERT_EQ(faces[i], int(i));
  // Sorted, the ranges at every depth tile the grid with little overlap
  // (a Morton curve's ranges are blocks of cells).
  for (int levels = 1; levels <= 8; ++levels) EXPECT_LT(RangeBoundsArea(sorted, g, levels), 1.6 * area) << levels;
  // Deterministic: the same input, the same order.
  std::vector<FacePatch> again = patches;
  SortPatchesSpatially(params, g.vertices, again);
  for (size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(again[i].face, sorted[i].face);
}

TEST(PatchOrder, TheImageDoesNotDependOnTheFacesOrder) {
  const std::string head =
      "Format 64 48 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 60\nTranslate -8 -2 14\nRotate -40 1 0 0\n"
      "WorldBegin\nLightSource \"distantlight\" 1 \"from\" [1 2 -1] \"to\" [0 0 0]\nSurface \"matte\"\n";
  FrameReport a, b;
  const Rendered one = RenderRib(head + Grid(16, 1).Rib() + "WorldEnd\n", 2, nullptr, &a);
  const Rendered two = RenderRib(head + Grid(16, 2).Rib() + "WorldEnd\n", 2, nullptr, &b);
  ASSERT_TRUE(one.error.empty()) << one.error;
  ASSERT_TRUE(two.error.empty()) << two.error;
  EXPECT_GT(Sum(one.image, 3), 0.2 * 64 * 48);  // the grid fills a fifth of the view (measured 694 pixels)
  EXPECT_EQ(a.micropolygons, b.micropolygons);
  float d = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(one.image.At(x, y)[c] - two.image.At(x, y)[c]));
  EXPECT_LT(d, 1e-5f);
}

}  // namespace
}  // namespace shl::reyes
