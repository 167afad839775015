// Motion blur over time: the hider's shutter intervals (hider.cpp) against
// closed forms for paths with motion keys inside the shutter, and the times
// of the rays shaders trace (raysampling.h RayTimes) against the
// time-averaged occlusion of a moving occluder.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/raytest.h"
#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

// 64 x 16 pixels over x in [-2, 2], y in [-0.5, 0.5] (16 pixels a unit),
// orthographic, 8x8 samples, box filter: a pixel's alpha is the fraction of
// its samples' (position, time) pairs the surface covers.
std::string View() {
  return "Format 64 16 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -2 2 -0.5 0.5\n"
         "PixelSamples 8 8\nPixelFilter \"box\" 1 1\nShutter 0 1\nWorldBegin\nSurface \"constant\"\nTranslate 0 0 2\n";
}

// The square x in [-1.5, -1] (taller than the view), moved by the motion block.
std::string MovingSquare(const std::string& motion) {
  return View() + motion + "Polygon \"P\" [-1.5 -1 0  -1 -1 0  -1 1 0  -1.5 1 0]\nWorldEnd\n";
}

// The largest difference over the columns between the image's mean alpha
// and the mean over the column's width of coverage(x).
template <typename Coverage>
double WorstColumn(const Image& img, Coverage coverage) {
  double worst = 0;
  for (int px = 0; px < img.width; ++px) {
    double alpha = 0, expected = 0;
    for (int y = 0; y < img.height; ++y) alpha += img.At(px, y)[3];
    const int n = 256;
    for (int k = 0; k < n; ++k) expected += coverage(-2 + (px + (k + 0.5) / n) / 16);
    worst = std::max(worst, std::abs(alpha / img.height - expected / n));
  }
  return worst;
}

// The time an offset moving over [0, 2] spends where the square covers x.
double Sweep(double x) { return std::clamp((x + 1.5) / 2, 0.0, 1.0) - std::clamp((x + 1) / 2, 0.0, 1.0); }

TEST(MotionBlur, AKeyInsideAShutterIntervalBoundsItsPath) {
  // Out to +2 by time 0.3, back by 1: every offset in [0, 2] is passed once
  // each way, for 2/2 of the time altogether, so the coverage is Sweep's.
  // The turn at 0.3 lies inside a shutter interval: the micropolygon's bound
  // there must hold its corners at 0.3 (the far end of the ramp).
  Rendered r = RenderRib(MovingSquare("MotionBegin [0 0.3 1]\nTranslate 0 0 0\nTranslate 2 0 0\nTranslate 0 0 0\nMotionEnd\n"));
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_LT(WorstColumn(r.image, Sweep), 0.02);
  // Column 46, x in [0.875, 0.9375]: covered by offsets in [x + 1, 2], so
  // only around time 0.3, for 1 - (x + 1) / 2 of the shutter on average.
  double alpha = 0;
  for (int y = 0; y < 16; ++y) alpha += r.image.At(46, y)[3];
  EXPECT_NEAR(alpha / 16, 1 - (0.90625 + 1) / 2, 0.01);
}

TEST(MotionBlur, KeysInsideTheShutterHoldTheEndsStill) {
  // Keys at 0.25 and 0.75 of a 0..1 shutter: the square rests at its first
  // place for a quarter, sweeps for half, rests at its last for a quarter.
  Rendered r = RenderRib(MovingSquare("MotionBegin [0.25 0.75]\nTranslate 0 0 0\nTranslate 2 0 0\nMotionEnd\n"));
  ASSERT_TRUE(r.error.empty()) << r.error;
  const auto coverage = [](double x) {
    return 0.25 * (x >= -1.5 && x <= -1) + 0.25 * (x >= 0.5 && x <= 1) + 0.5 * Sweep(x);
  };
  EXPECT_LT(WorstColumn(r.image, coverage), 0.02);
}

TEST(MotionBlur, ThreeKeysUnderDepthOfFieldRenderTheSameOnAnyThreadCount) {
  // A sphere rushing at a perspective camera through three keys, with depth
  // of field: bit-identical for 1 and 2 threads.
  const std::string rib =
      "Format 48 36 1\nPixelSamples 3 3\nShutter 0 1\nProjection \"perspective\" \"fov\" 40\n"
      "DepthOfField 2.8 0.3 5\nWorldBegin\nSurface \"constant\"\nMotionBegin [0 0.3 1]\nTranslate -1 0 6\n"
      "Translate 0.5 0.5 3\nTranslate 1 -0.5 8\nMotionEnd\nSphere 1 -1 1 360\nWorldEnd\n";
  Rendered one = RenderRib(rib, 1), two = RenderRib(rib, 2);
  ASSERT_TRUE(one.error.empty()) << one.error;
  EXPECT_EQ(one.image.pixels, two.image.pixels);
  EXPECT_GT(Sum(one.image, 3), 100);
}

// The occlusion tests see a 2 x 2 ground at z = 0 orthographically from
// below in 9 x 9 pixels of one unjittered sample each, float output
// (raytest::kGroundOptions).
using raytest::DiskFormFactor;
using raytest::kGroundOptions;

TEST(MotionBlur, OcclusionRaysAreSpreadOverTheShutter) {
  std::ofstream(TestDir() + "occlmoving.sl")
      << "surface occlmoving() { Ci = occlusion(P, normal(0, 0, 1), 1024); Oi = 1; }\n";
  // A 2 x 2 ground at z = 0 seen from below (orthographic, 9 x 9 pixels of
  // one unjittered sample: pixel (4 + k, 4) sees x = 2k/9) under a disk of
  // radius 1 at height 0.8 that slides from above the origin to x = 4 over
  // the first half of the shutter and rests there for the second.
  const std::string rib = kGroundOptions +
      "ShadingInterpolation \"smooth\"\nShutter 0 1\nTranslate 0 0 1\nWorldBegin\n"
      "Attribute \"visibility\" \"int trace\" [1]\nAttributeBegin\nSurface \"occlmoving\"\n"
      "Polygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]\nAttributeEnd\nAttributeBegin\n"
      "MotionBegin [0 0.5]\nTranslate 0 0 0.8\nTranslate 4 0 0.8\nMotionEnd\nDisk 0 1 360\nAttributeEnd\nWorldEnd\n";
  Rendered r = RenderRib(rib);
  ASSERT_TRUE(r.error.empty()) << r.error;
  for (int k = 0; k <= 4; ++k) {
    const double x = 2.0 * k / 9.0;
    // The occlusion averaged over the shutter: the disk's axis at 8t until
    // t = 1/2, then at 4.
    double expected = 0;
    const int n = 20000;
    for (int j = 0; j < n; ++j) {
      const double t = (j + 0.5) / n;
      expected += DiskFormFactor(1, 0.8, std::abs(x - std::min(8 * t, 4.0))) / n;
    }
    // At shutter open alone it would be DiskFormFactor(1, 0.8, x): 0.61 at x = 0.
    EXPECT_NEAR(r.image.At(4 + k, 4)[0], expected, 0.01) << "x = " << x;
  }
}

TEST(MotionBlur, AMovingSurfaceDoesNotOccludeItself) {
  std::ofstream(TestDir() + "occlself.sl")
      << "surface occlself() { Ci = occlusion(P, normal(0, 0, 1), 256); Oi = 1; }\n";
  // The ground alone, rising along its normal by 0.5 over the shutter: it is
  // shaded at shutter open, so rays that met its own later positions would
  // make it occlude itself completely; nothing else is there, so 0.
  const std::string rib = kGroundOptions +
      "Shutter 0 1\nTranslate 0 0 1\nWorldBegin\nAttribute \"visibility\" \"int trace\" [1]\n"
      "Surface \"occlself\"\nMotionBegin [0 1]\nTranslate 0 0 0\nTranslate 0 0 0.5\nMotionEnd\n"
      "Polygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]\nWorldEnd\n";
  Rendered r = RenderRib(rib);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_GT(Sum(r.image, 3), 40);  // the ground covers the frame
  for (int y = 1; y < 8; ++y)
    for (int x = 1; x < 8; ++x) EXPECT_LT(r.image.At(x, y)[0], 0.01) << x << "," << y;
}

}  // namespace
}  // namespace shl::reyes
