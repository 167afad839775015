// Geometry "teapot": Newell's patch data (teapot.h) is a closed-up surface
// whose patches meet, its control points span the teapot's known extent,
// and the renderer draws it where its silhouette must be.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/reyes/teapot.h"
#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

using Pt = std::array<float, 3>;
using Curve = std::array<Pt, 4>;

const Pt& Control(int patch, int row, int col) { return kTeapotPoints[kTeapotPatches[patch][row * 4 + col]]; }

// The four boundary curves of a patch: rows v = 0 and 1, columns u = 0 and 1.
std::array<Curve, 4> Boundaries(int patch) {
  std::array<Curve, 4> b;
  for (int i = 0; i < 4; ++i) {
    b[0][i] = Control(patch, 0, i), b[1][i] = Control(patch, 3, i);
    b[2][i] = Control(patch, i, 0), b[3][i] = Control(patch, i, 3);
  }
  return b;
}

bool SameCurve(const Curve& a, const Curve& b) {
  return a == b || std::equal(a.begin(), a.end(), b.rbegin());
}

TEST(Teapot, TableHas32PatchesOver306Points) {
  for (const auto& patch : kTeapotPatches)
    for (int i : patch) {
      EXPECT_GE(i, 0);
      EXPECT_LT(i, kTeapotPointCount);
    }
}

// Every boundary curve of a patch is a neighbour's boundary curve, or
// collapses to one point on the axis (the knob's top, the bottom's
// centre), or is one of the open edges the teapot has: at z = 2.4 the
// body's inner rim (r 1.4), the lid's edge (r 1.3) and the spout's tip;
// and where the handle and the spout end on the body, on the y = 0 plane
// within the body's radius 2.
TEST(Teapot, PatchesMeet) {
  int shared = 0, axis = 0, rim = 0, ends = 0;
  for (int p = 0; p < kTeapotPatchCount; ++p)
    for (const Curve& c : Boundaries(p)) {
      if (std::all_of(c.begin(), c.end(), [&](const Pt& q) { return q == c[0]; })) {
        EXPECT_EQ(c[0][0], 0.f) << "patch " << p;
        EXPECT_EQ(c[0][1], 0.f) << "patch " << p;
        ++axis;
        continue;
      }
      bool found = false;
      for (int o = 0; o < kTeapotPatchCount && !found; ++o)
        if (o != p)
          for (const Curve& d : Boundaries(o)) found = found || SameCurve(c, d);
      if (found) {
        ++shared;
        continue;
      }
      if (std::all_of(c.begin(), c.end(), [](const Pt& q) { return q[2] == 2.4f; })) {
        ++rim;
        continue;
      }
      for (const Pt& q : {c[0], c[3]}) {
        EXPECT_EQ(q[1], 0.f) << "patch " << p << " has an open edge off the y = 0 plane";
        EXPECT_LE(std::abs(q[0]), 2.f) << "patch " << p << " has an open edge outside the body";
      }
      ++ends;
    }
  EXPECT_EQ(axis, 8);  // 4 lid + 4 bottom patches meet at a point on the axis
  EXPECT_EQ(rim, 10);  // 4 rim, 4 lid edge, 2 spout tip
  EXPECT_EQ(ends, 6);  // handle's two ends and the spout's base
  EXPECT_EQ(shared, 32 * 4 - 8 - 10 - 6);
}

// The control points' hull (which bounds the Bezier surface): x from the
// handle at -3 to the spout's tip at 3.525, y within the body's radius 2,
// z from the bottom at 0 to the knob at 3.15.
TEST(Teapot, ControlHullIsNewellsExtent) {
  Pt lo{1e9f, 1e9f, 1e9f}, hi{-1e9f, -1e9f, -1e9f};
  for (const auto& patch : kTeapotPatches)
    for (int i : patch)
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], kTeapotPoints[i][k]), hi[k] = std::max(hi[k], kTeapotPoints[i][k]);
  EXPECT_EQ(lo, (Pt{-3.f, -2.f, 0.f}));
  EXPECT_EQ(hi, (Pt{3.525f, 2.f, 3.15f}));
}

// A view from above: the scene's x to the right, y up, 20 pixels a unit
// over [-4,4]x[-3,3].
constexpr int kW = 160, kH = 120;
constexpr double kPx = 20;
double ViewX(int px) { return -4 + (px + 0.5) / kPx; }
double ViewY(int py) { return 3 - (py + 0.5) / kPx; }

std::string TopView(const std::string& before = "") {
  return "Format 160 120 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -4 4 -3 3\n"
         "PixelSamples 4 4\nPixelFilter \"box\" 1 1\nTranslate 0 0 10\nScale 1 1 -1\nWorldBegin\n"
         "Surface \"constant\"\nColor 1 1 1\n" +
         before + "Geometry \"teapot\"\nWorldEnd\n";
}

// Which pixels the surface must cover, from the table alone: the patches
// evaluated densely (Bernstein form) and their points dropped into pixels.
std::vector<bool> Silhouette() {
  std::vector<bool> in(kW * kH, false);
  constexpr int n = 96;
  for (int p = 0; p < kTeapotPatchCount; ++p)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const double u = double(i) / n, v = double(j) / n;
        auto bern = [](double t, double b[4]) {
          const double s = 1 - t;
          b[0] = s * s * s, b[1] = 3 * t * s * s, b[2] = 3 * t * t * s, b[3] = t * t * t;
        };
        double bu[4], bv[4];
        bern(u, bu), bern(v, bv);
        double x = 0, y = 0;
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) {
            const Pt& q = Control(p, r, c);
            x += bu[c] * bv[r] * q[0], y += bu[c] * bv[r] * q[1];
          }
        const int px = int(std::floor((x + 4) * kPx)), py = int(std::floor((3 - y) * kPx));
        if (px >= 0 && px < kW && py >= 0 && py < kH) in[py * kW + px] = true;
      }
  return in;
}

TEST(Teapot, TopViewCoversItsSilhouette) {
  Rendered r = RenderRib(TopView());
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.image.width, kW);
  const std::vector<bool> expect = Silhouette();
  int covered = 0, expected = 0, mismatched = 0;
  for (int py = 0; py < kH; ++py)
    for (int px = 0; px < kW; ++px) {
      const float a = r.image.At(px, py)[3];
      const double x = ViewX(px), y = ViewY(py), rad = std::hypot(x, y);
      // No holes: the lid and rim (r < 1.45, through the gap between them
      // the pot's bottom) and the body are covered whole, also where the
      // rim-body and the body-bottom seams, both at r = 1.5, line up in
      // this view (the patches' shared borders are stitched).
      if (rad < 1.95) {
        EXPECT_NEAR(a, 1.f, 1e-4) << "hole at " << x << ", " << y;
      }
      // Nothing outside the control hull.
      if (x < -3.05 || x > 3.575 || std::abs(y) > 2.05) {
        EXPECT_EQ(a, 0.f) << "outside at " << x << ", " << y;
      }
      if (a > 0.5f) ++covered;
      if (expect[py * kW + px]) ++expected;
      if ((a > 0) != bool(expect[py * kW + px])) ++mismatched;
      if (a > 0) {
        EXPECT_NEAR(r.image.At(px, py)[0], a, 1e-4);  // constant white, premultiplied
      }
    }
  // The body disk alone is pi * 4 square units; handle and spout add more.
  EXPECT_GT(covered, 3.14159 * 4 * kPx * kPx);
  EXPECT_LT(mismatched, expected / 100) << covered << " covered, " << expected << " expected";
}

// The teapot is Bezier whatever Basis the RIB has set, and it leaves that
// Basis alone for the patches after it.
TEST(Teapot, IgnoresAndKeepsTheCurrentBasis) {
  Rendered a = RenderRib(TopView());
  Rendered b = RenderRib(TopView("Basis \"catmull-rom\" 1 \"b-spline\" 1\n"));
  ASSERT_TRUE(a.error.empty() && b.error.empty()) << a.error << b.error;
  EXPECT_EQ(a.image.pixels, b.image.pixels);
  // A catmull-rom patch after the teapot: 4x4 points of a plane at z = 5
  // whose catmull-rom patch spans only the middle square [-1,1]^2 (a Bezier
  // reading would span [-3,3]^2).
  std::string plane = "Patch \"bicubic\" \"P\" [";
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) plane += std::to_string(-3 + 2 * i) + " " + std::to_string(-3 + 2 * j) + " 5 ";
  plane += "]\n";
  std::string rib = TopView("Basis \"catmull-rom\" 1 \"catmull-rom\" 1\nGeometry \"teapot\"\nAttributeBegin\n"
                             "Color 0 0 0\n" + plane + "AttributeEnd\n");
  Rendered c = RenderRib(rib);
  ASSERT_TRUE(c.error.empty()) << c.error;
  // The black plane (above the teapot, nearer the camera) hides it over
  // [-1,1]^2 and nowhere else.
  for (int py = 0; py < kH; ++py)
    for (int px = 0; px < kW; ++px) {
      const double x = ViewX(px), y = ViewY(py);
      if (std::abs(x) < 0.95 && std::abs(y) < 0.95) {
        EXPECT_EQ(c.image.At(px, py)[0], 0.f) << x << ", " << y;
      }
      if (std::hypot(x, y) < 1.45 && (std::abs(x) > 1.05 || std::abs(y) > 1.05)) {
        EXPECT_NEAR(c.image.At(px, py)[0], 1.f, 1e-4) << x << ", " << y;
      }
    }
}

TEST(Teapot, OtherNamesDrawNothing) {
  std::string rib = TopView();
  rib.replace(rib.find("\"teapot\""), 8, "\"bunny\"");
  Rendered r = RenderRib(rib);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(ChannelSum(r.image, 3), 0.0);
}

}  // namespace
}  // namespace shl::reyes
