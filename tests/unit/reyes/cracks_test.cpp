// Shared edges of neighbouring patches meet without cracks: the teapot and
// patch meshes seen from above against a black background leak no
// background sample inside their silhouettes.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

std::string TeapotTopView(int w, int h, int samples) {
  return "Format " + std::to_string(w) + " " + std::to_string(h) +
         " 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -4 4 -3 3\n"
         "PixelSamples " + std::to_string(samples) + " " + std::to_string(samples) +
         "\nPixelFilter \"box\" 1 1\nTranslate 0 0 10\nScale 1 1 -1\nWorldBegin\n"
         "Surface \"constant\"\nColor 1 1 1\nGeometry \"teapot\"\nWorldEnd\n";
}

TEST(Cracks, TeapotFromAboveLeaksNothing) {
  for (int w : {160, 200, 320, 400, 640}) {
    const int h = w * 3 / 4;
    Rendered r = RenderRib(TeapotTopView(w, h, 4));
    ASSERT_TRUE(r.error.empty()) << r.error;
    int leaks = 0;
    const double px = w / 8.0;
    for (int py = 0; py < h; ++py)
      for (int x = 0; x < w; ++x) {
        const double sx = -4 + (x + 0.5) / px, sy = 3 - (py + 0.5) / px;
        if (std::hypot(sx, sy) < 1.95 && r.image.At(x, py)[3] < 1 - 1e-6f) ++leaks;
      }
    EXPECT_EQ(leaks, 0) << w << "x" << h;
  }
}

// A 2x2 bicubic PatchMesh (Bezier, 7 x 7 points) with bumps of different
// heights, so that its shared edges are curved and its patches dice at
// rates of their own, under a tilted perspective camera; it covers the
// whole image, so every sample must see it.
std::string BumpyMeshView(int size, const std::string& basis, double rate, const std::string& camera = "") {
  std::string rib = "Format " + std::to_string(size) + " " + std::to_string(size) +
                    " 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" 40\n" + camera +
                    "PixelSamples 6 6\nPixelFilter \"box\" 1 1\nTranslate 0 0 4\nRotate -35 1 0 0\nWorldBegin\n"
                    "Surface \"constant\"\nColor 1 1 1\nShadingRate " + std::to_string(rate) + "\n" + basis + "PatchMesh \"bicubic\" 7 \"nonperiodic\" 7 \"nonperiodic\" \"P\" [";
  for (int j = 0; j < 7; ++j)
    for (int i = 0; i < 7; ++i) {
      const double x = -6 + 2.0 * i, y = -6 + 2.0 * j;
      const double z = 0.9 * std::sin(1.7 * i + 0.3) * std::cos(1.3 * j + 0.5) + (i == 3 || j == 3 ? 0.6 : 0);
      rib += std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + " ";
    }
  return rib + "]\nWorldEnd\n";
}

TEST(Cracks, PatchMeshCoversTheWholeImage) {
  for (const std::string basis : {"", "Basis \"catmull-rom\" 1 \"catmull-rom\" 1\n"})
    for (int size : {96, 128, 160})
    for (double rate : {9.0, 25.0}) {
      Rendered r = RenderRib(BumpyMeshView(size, basis, rate));
      ASSERT_TRUE(r.error.empty()) << r.error;
      int leaks = 0;
      for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) leaks += r.image.At(x, y)[3] < 1 - 1e-6f;
      EXPECT_EQ(leaks, 0) << size << " rate " << rate << " " << basis;
    }
}

// Under depth of field each patch dices coarser by its own circle of
// confusion (GeometricApproximation "focusfactor", 1 by default): the
// borders they share must still halve alike.
TEST(Cracks, PatchMeshUnderDepthOfFieldCoversTheWholeImage) {
  // (Both leaked 3 to 24 pixels while borders halved by each patch's own
  // blur-scaled side.)
  for (const char* dof : {"DepthOfField 1 1 3\n", "DepthOfField 1 2 6\n"})
    for (int size : {96, 128}) {
      const double rate = 9;
      Rendered r = RenderRib(BumpyMeshView(size, "", rate, dof));
      ASSERT_TRUE(r.error.empty()) << r.error;
      int leaks = 0;
      for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) leaks += r.image.At(x, y)[3] < 1 - 1e-6f;
      EXPECT_EQ(leaks, 0) << size << " rate " << rate << dof;
    }
}

// CSG: two unit spheres, orthographic, 50 pixels a unit, constant colours:
// A white at the origin, B red; `placeB` positions B.
constexpr int kCsgSize = 200;
constexpr double kCsgPx = 50;
std::string CsgView(const std::string& op, const std::string& placeB, const std::string& extra = "") {
  return "Format 200 200 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -2 2 -2 2\n"
         "PixelSamples 4 4\nPixelFilter \"box\" 1 1\nTranslate 0 0 5\nWorldBegin\nSurface \"constant\"\n" + extra +
         "SolidBegin \"" + op + "\"\n"
         "SolidBegin \"primitive\"\nColor 1 1 1\nSphere 1 -1 1 360\nSolidEnd\n"
         "SolidBegin \"primitive\"\nAttributeBegin\nColor 1 0 0\n" + placeB + "Sphere 1 -1 1 360\nAttributeEnd\nSolidEnd\n"
         "SolidEnd\nWorldEnd\n";
}

// Coverage (alpha) and red-only coverage (red minus green) in pixels.
void Coverage(const Image& img, double* all, double* red) {
  *all = ChannelSum(img, 3), *red = ChannelSum(img, 0) - ChannelSum(img, 1);
}

// Side by side (centres 1 apart): the intersection's outline is the lens
// of the two disks, 2 acos(1/2) - sqrt(3)/2 square units; the union is
// both disks.
TEST(Csg, IntersectionOfSideBySideSpheresIsTheLens) {
  const double lens = 2 * std::acos(0.5) - std::sqrt(3.0) / 2;
  const double disk = M_PI;
  for (const char* shift : {"Translate 1 0 0\n"}) {
    Rendered r = RenderRib(CsgView("intersection", shift));
    ASSERT_TRUE(r.error.empty()) << r.error;
    double all, red;
    Coverage(r.image, &all, &red);
    EXPECT_NEAR(all, lens * kCsgPx * kCsgPx, 0.01 * lens * kCsgPx * kCsgPx);
    Rendered u = RenderRib(CsgView("union", shift));
    ASSERT_TRUE(u.error.empty()) << u.error;
    Coverage(u.image, &all, &red);
    EXPECT_NEAR(all, (2 * disk - lens) * kCsgPx * kCsgPx, 0.01 * (2 * disk - lens) * kCsgPx * kCsgPx);
  }
}

// B 0.8 in front of A on the axis: A minus B is A's disk with a dimple
// where B's back shows (red) over radius sqrt(0.84) (where 2 sqrt(1 -
// r^2) = 0.8) and A's front (white) on the ring outside it; A and B
// together (intersection) are white over that radius and nothing else.
TEST(Csg, DifferenceShowsTheBite) {
  const double inner = M_PI * 0.84 * kCsgPx * kCsgPx, ring = M_PI * 0.16 * kCsgPx * kCsgPx;
  for (const char* sides : {"", "Sides 1\n"}) {
    Rendered d = RenderRib(CsgView("difference", "Translate 0 0 -0.8\n", sides));
    ASSERT_TRUE(d.error.empty()) << d.error;
    double all, red;
    Coverage(d.image, &all, &red);
    EXPECT_NEAR(all, inner + ring, 0.01 * (inner + ring)) << sides;
    EXPECT_NEAR(red, inner, 0.01 * inner) << sides;
    // The centre pixel sees the bite, a pixel at radius 0.96 A's front.
    const int c = kCsgSize / 2;
    EXPECT_EQ(d.image.At(c, c)[1], 0.f);
    EXPECT_EQ(d.image.At(c, c)[0], 1.f);
    EXPECT_EQ(d.image.At(c + int(0.96 * kCsgPx), c)[1], 1.f);
    Rendered i = RenderRib(CsgView("intersection", "Translate 0 0 -0.8\n", sides));
    ASSERT_TRUE(i.error.empty()) << i.error;
    Coverage(i.image, &all, &red);
    EXPECT_NEAR(all, inner, 0.01 * inner) << sides;
    EXPECT_NEAR(red, 0, 1) << sides;
  }
}

// The union of equal spheres on one axis: B, in front, covers A's disk.
TEST(Csg, UnionDrawsBothWhole) {
  Rendered u = RenderRib(CsgView("union", "Translate 0 0 -0.8\n"));
  ASSERT_TRUE(u.error.empty()) << u.error;
  double all, red;
  Coverage(u.image, &all, &red);
  EXPECT_NEAR(all, M_PI * kCsgPx * kCsgPx, 0.01 * M_PI * kCsgPx * kCsgPx);
  EXPECT_NEAR(red, M_PI * kCsgPx * kCsgPx, 0.01 * M_PI * kCsgPx * kCsgPx);
}

}  // namespace
}  // namespace shl::reyes
