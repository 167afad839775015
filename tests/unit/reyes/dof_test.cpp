// Depth of field's lens regions (renderer/reyes/lensregions.h) against a
// brute-force scan of every sample: the samples a micropolygon covers
// through some lens point must all be offered to the exact test, each once,
// while most of the others are not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "renderer/reyes/lensregions.h"
#include "tests/unit/reyes/reyestest.h"
#include "util/random.h"

namespace shl::reyes {
namespace {

struct Bucket {
  Rect rect{100, 40, 120, 56};
  int spp = 36;
  std::vector<float> sx, sy, lx, ly;
};

// Samples jittered in their pixel, lens points uniform on the unit disk.
Bucket MakeBucket(uint64_t seed) {
  Bucket b;
  SplitMix64 rng{seed};
  for (int y = b.rect.y0; y < b.rect.y1; ++y)
    for (int x = b.rect.x0; x < b.rect.x1; ++x)
      for (int k = 0; k < b.spp; ++k) {
        b.sx.push_back(float(x) + rng.UniformFloat() * 0.999f), b.sy.push_back(float(y) + rng.UniformFloat() * 0.999f);
        float u, v;
        do u = 2 * rng.UniformFloat() - 1, v = 2 * rng.UniformFloat() - 1;
        while (u * u + v * v > 1);
        b.lx.push_back(u), b.ly.push_back(v);
      }
  return b;
}

// Whether sample s lies in the box of the corners shifted by its lens
// point, rounded to float as the hider rounds them.
bool InShiftedBox(const Bucket& b, size_t s, const double p[4][2], const double k[4][2]) {
  float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
  for (int c = 0; c < 4; ++c) {
    const float x = float(p[c][0] + k[c][0] * b.lx[s]), y = float(p[c][1] + k[c][1] * b.ly[s]);
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  }
  return b.sx[s] >= x0 && b.sx[s] <= x1 && b.sy[s] >= y0 && b.sy[s] <= y1;
}

TEST(LensRegions, OfferEverySampleAMicropolygonCanCoverOnceAndFewOthers) {
  const Bucket b = MakeBucket(7);
  LensRegions regions;
  regions.Build(b.rect, b.spp, b.sx, b.sy, b.lx, b.ly);
  SplitMix64 rng{11};
  size_t covered = 0, offered = 0, trials = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // A micropolygon about 2 pixels wide near the bucket, its corners at
    // different depths: shifts of 2 to 8 pixels per unit of lens, either sign.
    const double cx = 98 + 24 * rng.UniformFloat(), cy = 38 + 20 * rng.UniformFloat();
    const double blur = (rng.UniformFloat() < 0.5 ? -1 : 1) * (2 + 6 * rng.UniformFloat());
    double p[4][2], k[4][2];
    for (int c = 0; c < 4; ++c) {
      p[c][0] = cx + ((c == 1 || c == 2) ? 2 : 0) + 0.3 * rng.UniformFloat();
      p[c][1] = cy + (c >= 2 ? 2 : 0) + 0.3 * rng.UniformFloat();
      const double shift = blur * (1 + 0.2 * rng.UniformFloat());
      k[c][0] = shift, k[c][1] = -shift;
    }
    LensFootprint f;
    f.Set(p, k);
    std::multiset<int> seen;
    for (int r = 0; r < LensRegions::kRegions * LensRegions::kRegions; ++r)
      regions.ForCandidates(r, b.rect.x0, b.rect.x1 - 1, b.rect.y0, b.rect.y1 - 1, f,
                            [&](int s, float x, float y, float lensX, float lensY) {
                              EXPECT_EQ(x, b.sx[size_t(s)]);
                              EXPECT_EQ(y, b.sy[size_t(s)]);
                              EXPECT_EQ(lensX, b.lx[size_t(s)]);
                              EXPECT_EQ(lensY, b.ly[size_t(s)]);
                              seen.insert(s);
                            });
    for (int s : seen) ASSERT_EQ(seen.count(s), 1u) << "sample " << s << " offered twice";
    for (size_t s = 0; s < b.sx.size(); ++s)
      if (InShiftedBox(b, s, p, k)) {
        ++covered;
        ASSERT_TRUE(seen.count(int(s))) << "trial " << trial << ": sample " << s << " in the box was not offered";
      }
    offered += seen.size(), ++trials;
  }
  ASSERT_GT(covered, 1000u);  // the trials do reach the bucket's samples
  // Offered are the samples within the footprint's bound, a little more
  // than the shifted boxes (1.16 times here), and a hundredth of the bucket.
  EXPECT_LT(double(offered), 1.5 * double(covered));
  EXPECT_LT(double(offered) / double(trials), 0.03 * double(b.sx.size()));
}

TEST(LensRegions, BoundsAreThoseOfTheSamplesOfARegionColumnAndRow) {
  const Bucket b = MakeBucket(3);
  LensRegions regions;
  regions.Build(b.rect, b.spp, b.sx, b.sy, b.lx, b.ly);
  int nonEmpty = 0;
  for (int r = 0; r < LensRegions::kRegions * LensRegions::kRegions; ++r) {
    float lx0, lx1, ly0, ly1;
    if (!regions.Bounds(r, &lx0, &lx1, &ly0, &ly1)) continue;
    ++nonEmpty;
    const float step = 2.0f / LensRegions::kRegions;
    const float rx0 = -1 + step * float(r % LensRegions::kRegions), ry0 = -1 + step * float(r / LensRegions::kRegions);
    EXPECT_GE(lx0, rx0 - 1e-6f);
    EXPECT_LE(lx1, rx0 + step + 1e-6f);
    EXPECT_GE(ly0, ry0 - 1e-6f);
    EXPECT_LE(ly1, ry0 + step + 1e-6f);
    // A lens column's x range and a lens row's y range hold each of their regions'.
    float c0, c1, r0, r1;
    ASSERT_TRUE(regions.ColumnBounds(r % LensRegions::kRegions, &c0, &c1));
    ASSERT_TRUE(regions.RowBounds(r / LensRegions::kRegions, &r0, &r1));
    EXPECT_LE(c0, lx0);
    EXPECT_GE(c1, lx1);
    EXPECT_LE(r0, ly0);
    EXPECT_GE(r1, ly1);
  }
  // The regions that hold samples are the squares the lens disk reaches
  // into (the 11520 samples fill each): with 8x8 all but the four corners,
  // with 4x4 all.
  int reached = 0;
  for (int r = 0; r < LensRegions::kRegions * LensRegions::kRegions; ++r) {
    const double step = 2.0 / LensRegions::kRegions;
    const double x0 = -1 + step * (r % LensRegions::kRegions), y0 = -1 + step * (r / LensRegions::kRegions);
    const double nx = std::clamp(0.0, x0, x0 + step), ny = std::clamp(0.0, y0, y0 + step);
    reached += nx * nx + ny * ny < 1;
  }
  EXPECT_EQ(nonEmpty, reached);
  EXPECT_GT(nonEmpty, LensRegions::kRegions * LensRegions::kRegions / 2);
}

TEST(DepthOfField, ABlurredSquareKeepsItsCoverageWhateverTheBuckets) {
  // fov 90 on 64x64: 32 pixels a screen unit. A square of side 0.5 facing
  // the camera at depth 4 covers 4x4 pixels in focus; focused at 2 through
  // a lens of radius 0.5 its circle of confusion is 0.5 (1/2 - 1/4) = 0.125
  // screen units, 4 pixels: spread over about 12x12 pixels, the coverage
  // summed over the image is still its 16 pixels (a sample the lens regions
  // failed to offer would lose some), and the bucket size, which changes
  // each bucket's grouping of the samples, does not change a bit.
  const std::string rib =
      "Format 64 64 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" 90\nPixelSamples 8 8\n"
      "PixelFilter \"box\" 1 1\nDepthOfField 1 1 2\nWorldBegin\nSurface \"constant\"\n"
      "Polygon \"P\" [-0.25 -0.25 4  0.25 -0.25 4  0.25 0.25 4  -0.25 0.25 4]\nWorldEnd\n";
  auto render = [&](int bucket) {
    const std::string b = std::to_string(bucket);
    return RenderRib("Option \"limits\" \"bucketsize\" [" + b + " " + b + "]\n" + rib);
  };
  const Rendered big = render(64), small = render(4);
  ASSERT_EQ(big.error, "");
  ASSERT_EQ(small.error, "");
  EXPECT_NEAR(ChannelSum(big.image, 3), 16, 0.5);
  // Blurred: pixel 37, 3 beyond the square's edge (x 30 .. 34), is reached; its centre is far from covered.
  EXPECT_GT(big.image.At(37, 32)[3], 0.05f);
  EXPECT_LT(big.image.At(32, 32)[3], 0.5f);
  ASSERT_EQ(big.image.pixels.size(), small.image.pixels.size());
  for (size_t i = 0; i < big.image.pixels.size(); ++i) ASSERT_EQ(big.image.pixels[i], small.image.pixels[i]) << "value " << i;
}

}  // namespace
}  // namespace shl::reyes
