// Point-based occlusion over shrender's grids (pointbased/gridshading.h
// through renderer/reyes/pointocclusion.cpp): the occlusion pass of
// tests/data/pointbased with the default "maxvariation" (most points
// interpolated between lookups) against "maxvariation" 0 (every point
// looked up).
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

}  // namespace
}  // namespace shl::reyes
