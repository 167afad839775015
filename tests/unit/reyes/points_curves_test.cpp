// Points and Curves against closed forms: discs of pi r^2, straight
// ribbons of width x length, cubic ribbons against a brute-force integral
// of width times speed, ribbons oriented by N.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/unit/reyes/coverage.h"

namespace shl::reyes {
namespace {

Rendered RenderGeometry(const std::string& geometry, const std::string& pre = "") {
  return RenderQuietly(Ortho128() + pre + "WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n" + geometry + "\nWorldEnd\n");
}

TEST(Points, DiscsCoverPiR2EachFacingTheCamera) {
  // constantwidth 0.5: r = 0.25; four points far apart.
  Rendered r = RenderGeometry("Points \"P\" [-1 -1 0  1 -1 0  -1 1 0  1 1 2] \"constantwidth\" [0.5]\n"
                              "  \"vertex color Cs\" [1 0 0  0 1 0  0 0 1  1 1 0]");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_NEAR(CoveredArea(r.image), 4 * kPi * 0.25 * 0.25, 0.01 * 4 * kPi * 0.0625);
  const float* red = r.image.At(32, 96);  // the point at (-1, -1)
  EXPECT_NEAR(red[0], 1, 1e-5);
  EXPECT_NEAR(red[1], 0, 1e-5);
  // Per-point widths, in the current space (scaled by 0.5).
  Rendered w = RenderGeometry("Scale 0.5 0.5 0.5\nPoints \"P\" [-2 -2 0  2 -2 0  -2 2 0  2 2 0] \"width\" [0.5 1 1.5 2]");
  ASSERT_TRUE(w.error.empty()) << w.error;
  const double want = kPi / 4 * 0.25 * (0.25 + 1 + 2.25 + 4);
  EXPECT_NEAR(CoveredArea(w.image), want, 0.01 * want);
  // Default width 1.
  Rendered d = RenderGeometry("Points \"P\" [0 0 0]");
  ASSERT_TRUE(d.error.empty()) << d.error;
  EXPECT_NEAR(CoveredArea(d.image), kPi / 4, 0.01 * kPi / 4);
}

TEST(Points, PerspectiveDiscsShrinkWithDistance) {
  // fov 90 at 128 pixels: 64 pixels per unit of x/z. A disc of radius
  // 0.25 at depth 4 covers pi (0.25 * 64 / 4)^2 pixels, whichever way it is
  // off the axis (it faces the eye, a sphere's silhouette nearly).
  Rendered r = RenderQuietly(
      "Format 128 128 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" 90\nPixelSamples 4 4\n"
      "PixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\nPoints \"P\" [0 0 4] \"constantwidth\" [0.5]\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  double pixels = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) pixels += r.image.At(x, y)[3];
  EXPECT_NEAR(pixels, kPi * 16, 0.02 * kPi * 16);
}

TEST(Curves, AStraightLinearCurveCoversWidthTimesLength) {
  Rendered r = RenderGeometry("Curves \"linear\" [2] \"nonperiodic\" \"P\" [-1.5 -0.5 0  1.5 0.5 1] \"constantwidth\" [0.25]");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_NEAR(CoveredArea(r.image), 0.25 * std::sqrt(9.0 + 1.0), 0.01);  // its projection: length sqrt(10)
  // Varying width: a trapezoid, (0.1 + 0.5) / 2 * 3.
  Rendered v = RenderGeometry("Curves \"linear\" [2] \"nonperiodic\" \"P\" [-1.5 0 0  1.5 0 0] \"width\" [0.1 0.5]");
  ASSERT_TRUE(v.error.empty()) << v.error;
  EXPECT_NEAR(CoveredArea(v.image), 0.9, 0.01);
  // Given N, the ribbon turns to it: N at 60 degrees from the view shows
  // cos 60 of the width.
  Rendered n = RenderGeometry(
      "Curves \"linear\" [2] \"nonperiodic\" \"P\" [-1.5 0 0  1.5 0 0] \"constantwidth\" [0.5]\n"
      "  \"N\" [0 0.8660254 -0.5  0 0.8660254 -0.5]");
  ASSERT_TRUE(n.error.empty()) << n.error;
  EXPECT_NEAR(CoveredArea(n.image), 0.5 * 3 * 0.5, 0.01);
}

TEST(Curves, APeriodicLinearSquareLoopCoversItsFourRibbons) {
  // Four ribbons of width w along a square of side 2: their union is 4 * 2w
  // less the four w/2 x w/2 squares where neighbours overlap at the corners.
  Rendered r = RenderGeometry("Curves \"linear\" [4] \"periodic\" \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] \"constantwidth\" [0.2]");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_NEAR(CoveredArea(r.image), 4 * 2 * 0.2 - 0.2 * 0.2, 0.01);
  EXPECT_EQ(r.image.At(64, 64)[3], 0.f);  // the middle stays open
  // Nonperiodic: three sides only, two corners.
  Rendered open = RenderGeometry("Curves \"linear\" [4] \"nonperiodic\" \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] \"constantwidth\" [0.2]");
  ASSERT_TRUE(open.error.empty()) << open.error;
  EXPECT_NEAR(CoveredArea(open.image), 3 * 2 * 0.2 - 0.5 * 0.2 * 0.2, 0.01);
}

// The area of a planar cubic ribbon: the integral of width times speed
// (the curvature terms of its two halves cancel), summed finely.
double RibbonArea(const float m[16], const std::vector<double>& xy, int step, const std::vector<double>& widths) {
  const int n = int(xy.size() / 2), segments = (n - 4) / step + 1;
  double area = 0;
  const int samples = 20000;
  for (int s = 0; s < segments; ++s)
    for (int i = 0; i < samples; ++i) {
      const double t = (i + 0.5) / samples;
      const double dT[4] = {3 * t * t, 2 * t, 1, 0};
      double dx = 0, dy = 0;
      for (int j = 0; j < 4; ++j) {
        double w = 0;
        for (int k = 0; k < 4; ++k) w += dT[k] * m[k * 4 + j];
        dx += w * xy[size_t(2 * (s * step + j))], dy += w * xy[size_t(2 * (s * step + j) + 1)];
      }
      const double width = widths[size_t(s)] + t * (widths[size_t(s) + 1] - widths[size_t(s)]);
      area += width * std::hypot(dx, dy) / samples;
    }
  return area;
}

TEST(Curves, CubicRibbonsCoverTheIntegralOfWidthTimesSpeed) {
  const std::vector<double> xy = {-1.8, -1, -1, 1.5, 0, -1.5, 0.5, 0.2, 1, 1.2, 1.8, 1.5, 1.5, -1};
  std::string p = "\"P\" [";
  for (size_t i = 0; i < xy.size(); i += 2) p += std::to_string(xy[i]) + " " + std::to_string(xy[i + 1]) + " 0 ";
  p += "]";
  {
    // Bezier, step 3: two segments.
    const float bezier[16] = {-1, 3, -3, 1, 3, -6, 3, 0, -3, 3, 0, 0, 1, 0, 0, 0};
    Rendered r = RenderGeometry("Curves \"cubic\" [7] \"nonperiodic\" " + p + " \"width\" [0.1 0.3 0.05]",
                                "Basis \"bezier\" 3 \"bezier\" 3\n");
    ASSERT_TRUE(r.error.empty()) << r.error;
    const double want = RibbonArea(bezier, xy, 3, {0.1, 0.3, 0.05});
    EXPECT_NEAR(CoveredArea(r.image), want, 0.006 * want);
  }
  {
    // B-spline, step 1: four segments (the default Basis is bezier, so this
    // also checks that Basis reaches the curves).
    const float bspline[16] = {-1.f / 6, 3.f / 6, -3.f / 6, 1.f / 6, 3.f / 6, -6.f / 6, 3.f / 6, 0,
                               -3.f / 6, 0,       3.f / 6,  0,       1.f / 6, 4.f / 6,  1.f / 6, 0};
    Rendered r = RenderGeometry("Curves \"cubic\" [7] \"nonperiodic\" " + p + " \"constantwidth\" [0.1]",
                                "Basis \"b-spline\" 1 \"b-spline\" 1\n");
    ASSERT_TRUE(r.error.empty()) << r.error;
    const double want = RibbonArea(bspline, xy, 1, {0.1, 0.1, 0.1, 0.1, 0.1});
    EXPECT_NEAR(CoveredArea(r.image), want, 0.006 * want);
  }
}

TEST(Curves, BadCountsAreOneWarningAndTheCurvesAreSkipped) {
  Rendered r = RenderGeometry("Curves \"cubic\" [5] \"nonperiodic\" \"P\" [0 0 0 1 0 0 1 1 0 0 1 0 0 2 0]");
  EXPECT_FALSE(r.error.empty());  // the front end or the renderer says why; nothing is drawn, no crash
}

}  // namespace
}  // namespace shl::reyes
