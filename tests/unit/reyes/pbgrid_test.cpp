// Point-based occlusion over shrender's grids (pointbased/gridshading.h
// through renderer/reyes/pointocclusion.cpp): the occlusion pass of
// tests/data/pointbased with the default "maxvariation" (most points
// interpolated between lookups) against "maxvariation" 0 (every point
// looked up), and a polygon mesh's grids, which are never interpolated.
#include <cmath>
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/unit/reyes/shrendertest.h"

namespace shl::reyes {
namespace {

// The occlusion pass at 32 x 32, one unjittered sample a pixel, unquantised,
// the surface shader's extra parameters added; written as name.rib.
void WritePass(const std::string& dir, const std::string& name, const std::string& params) {
  std::string rib = Slurp(dir + "occlusion.rib");
  auto replace = [&](const std::string& from, const std::string& to) {
    const size_t at = rib.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    rib.replace(at, from.size(), to);
  };
  replace("Format 64 64 1", "Format 32 32 1\nPixelSamples 1 1\nHider \"hidden\" \"jitter\" [0]\nQuantize \"rgba\" 0 0 0 0");
  replace("\"filename\" \"area.ptc\"", "\"filename\" \"area.ptc\" " + params);
  replace("occlusion.tif", name + ".tif");
  std::ofstream(dir + name + ".rib") << rib;
}

TEST(PointBasedGridPass, InterpolatedLookupsAgreeWithLookingEveryPointUp) {
  const std::string dir = SceneFromData("pbgrid", "pointbased");
  RunResult r = Exec(dir, kShrender + " -q bake.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  WritePass(dir, "interpolated", "");
  WritePass(dir, "every", "\"maxvariation\" 0");
  for (const char* name : {"interpolated", "every"}) {
    r = Exec(dir, kShrender + " -q " + name + ".rib");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "");
  }
  auto a = ReadImage(dir + "interpolated.tif"), b = ReadImage(dir + "every.tif");
  ASSERT_TRUE(a) << a.message();
  ASSERT_TRUE(b) << b.message();
  double sum = 0, worst = 0;
  int differ = 0, n = 0;
  for (int y = 0; y < a->height; ++y)
    for (int x = 0; x < a->width; ++x)
      for (int c = 0; c < 2; ++c) {  // occlusion, colour bleeding
        const double e = std::abs(double(a->At(x, y)[c]) - b->At(x, y)[c]);
        sum += e, worst = std::max(worst, e), ++n, differ += e > 0;
      }
  std::printf("interpolated vs every point looked up: %d of %d values differ, mean %.5f, max %.5f\n", differ, n,
              sum / n, worst);
  // "maxvariation" reaches the lookups (0 changes the image: the points
  // between lookups are looked up, the lookups grouped differently)...
  EXPECT_GT(differ, 0);
  // ...and the interpolated points stay within the variation allowed
  // between the lookups around them.
  EXPECT_LT(sum / n, 0.003);
  EXPECT_LT(worst, 0.02);
}

TEST(PointBasedGridPass, PolygonMeshGridsAreLookedUpPointByPoint) {
  // A polygon mesh's grid stacks its faces along v (two columns): its
  // index neighbours are not surface neighbours, so it is never
  // interpolated, however large "maxvariation" is. The same ground as one
  // Polygon (a parametric grid) is interpolated.
  const std::string dir = SceneFromData("pbgrid_mesh", "pointbased");
  RunResult r = Exec(dir, kShrender + " -q bake.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  std::string scene = Slurp(dir + "scene.rib");
  const std::string polygon = "Polygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]";
  const size_t at = scene.find(polygon);
  ASSERT_NE(at, std::string::npos);
  // The ground as a mesh of 32 x 32 quads, each a pixel: small enough to
  // be diced as one micropolygon a face (polygonmesh.h's face grids).
  constexpr int kQuads = 32;
  std::string counts, indices, points;
  for (int j = 0; j < kQuads; ++j)
    for (int i = 0; i < kQuads; ++i) {
      const int v = j * (kQuads + 1) + i;
      counts += "4 ";
      indices += std::to_string(v) + " " + std::to_string(v + 1) + " " + std::to_string(v + kQuads + 2) + " " +
                 std::to_string(v + kQuads + 1) + " ";
    }
  for (int j = 0; j <= kQuads; ++j)
    for (int i = 0; i <= kQuads; ++i)
      points += std::to_string(-1 + 2.0 * i / kQuads) + " " + std::to_string(-1 + 2.0 * j / kQuads) + " 0 ";
  scene.replace(at, polygon.size(), "PointsPolygons [" + counts + "] [" + indices + "] \"P\" [" + points + "]");
  std::ofstream(dir + "meshscene.rib") << scene;
  auto render = [&](const std::string& name, const std::string& params, bool mesh) {
    WritePass(dir, name, params);
    if (mesh) {
      std::string rib = Slurp(dir + name + ".rib");
      const size_t s = rib.find("ReadArchive \"scene.rib\"");
      EXPECT_NE(s, std::string::npos);
      if (s != std::string::npos) rib.replace(s, 24, "ReadArchive \"meshscene.rib\"");
      std::ofstream(dir + name + ".rib") << rib;
    }
    RunResult run = Exec(dir, kShrender + " -q " + name + ".rib");
    EXPECT_EQ(run.code, 0) << run.err;
    return ReadImage(dir + name + ".tif");
  };
  // Ground pixels (beyond the sphere's 4.8 pixel radius) that differ
  // between "maxvariation" 10 (everything between lookups interpolated)
  // and 0.
  auto groundDiffers = [&](bool mesh) {
    auto a = render(mesh ? "mesh10" : "poly10", "\"maxvariation\" 10", mesh);
    auto b = render(mesh ? "mesh0" : "poly0", "\"maxvariation\" 0", mesh);
    EXPECT_TRUE(a && b);
    int differ = 0;
    if (a && b)
      for (int y = 0; y < a->height; ++y)
        for (int x = 0; x < a->width; ++x)
          if (std::hypot(x + 0.5 - 16, y + 0.5 - 16) > 6)
            for (int c = 0; c < 2; ++c) differ += a->At(x, y)[c] != b->At(x, y)[c];
    return differ;
  };
  EXPECT_EQ(groundDiffers(true), 0);
  EXPECT_GT(groundDiffers(false), 0);
}

}  // namespace
}  // namespace shl::reyes
