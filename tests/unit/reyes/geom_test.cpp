// Geometry against closed forms: polygons with holes and non-convex faces,
// bicubic patches in every basis, patch meshes, NuPatch, and primitive
// variables carried onto the grids.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/reyes/triangulate.h"
#include "tests/unit/reyes/reyestest.h"
#include "tests/unit/sl/services_testutil.h"

namespace shl::reyes {
namespace {

using sl::testing::Recorder;

// A square orthographic view of [-2,2]^2 at `res` pixels a side, box
// filtered, unquantized, constant-shaded.
std::string View(int res = 64) {
  return "Format " + std::to_string(res) + " " + std::to_string(res) +
         " 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -2 2 -2 2\n"
         "PixelSamples 4 4\nPixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\n";
}

// Covered area in scene units (the 64x64 view has 256 pixels a unit).
double Area(const Rendered& r) { return ChannelSum(r.image, 3) * 16.0 / (r.image.width * r.image.width); }

// The centre of pixel (px, py) of the view in scene units.
double PixelX(int px, int res = 64) { return -2 + (px + 0.5) * 4.0 / res; }
double PixelY(int py, int res = 64) { return 2 - (py + 0.5) * 4.0 / res; }

struct Rec {
  Recorder rec;
  ScopedErrorHandler scope{&rec};
};

Rendered RenderQuietly(const std::string& rib) {
  Rec r;
  Rendered out = RenderRib(rib);
  EXPECT_TRUE(out.error.empty()) << out.error;
  EXPECT_TRUE(r.rec.messages.empty()) << r.rec.messages[0];
  return out;
}

TEST(Polygons, NonConvexFacesAndHolesCoverTheirArea) {
  // A five-pointed star: ten vertices alternating radii R and r.
  std::string star = "Polygon \"P\" [";
  const double R = 1.8, rIn = 0.7;
  for (int k = 0; k < 10; ++k) {
    const double a = kPi / 2 + k * kPi / 5, rad = k % 2 ? rIn : R;
    star += std::to_string(rad * std::cos(a)) + " " + std::to_string(rad * std::sin(a)) + " 1 ";
  }
  star += "]";
  struct Case {
    std::string geometry;
    double area;
  } cases[] = {
      {"Polygon \"P\" [-1 -1 1  1 -1 1  1 0 1  0 0 1  0 1 1  -1 1 1]", 3.0},  // an L
      {"Polygon \"P\" [-1 -1 1  0 -0.5 1  1 -1 1  1 1 1  -1 1 1]", 3.5},      // a notched quad-like pentagon
      {"Polygon \"P\" [-1 -1 1  1 -1 1  0 -0.5 1  1 1 1  -1 1 1]", 3.0},      // non-convex at the third vertex
      {"Polygon \"P\" [0 0 1  1 0 1  1 1 1  0.8 0.2 1]", 0.2},  // a dart
      {star, 5 * R * rIn * std::sin(kPi / 5)},
      // A square with a square hole, the hole wound either way.
      {"GeneralPolygon [4 4] \"P\" [-1.5 -1.5 1  1.5 -1.5 1  1.5 1.5 1  -1.5 1.5 1 "
       " -0.5 -0.5 1  -0.5 0.5 1  0.5 0.5 1  0.5 -0.5 1]", 8.0},
      {"GeneralPolygon [4 4] \"P\" [-1.5 -1.5 1  1.5 -1.5 1  1.5 1.5 1  -1.5 1.5 1 "
       " -0.5 -0.5 1  0.5 -0.5 1  0.5 0.5 1  -0.5 0.5 1]", 8.0},
      // Two holes, one triangular, side by side (the bridges must not cross).
      {"GeneralPolygon [4 4 3] \"P\" [-1.5 -1 1  1.5 -1 1  1.5 1 1  -1.5 1 1 "
       " -1 -0.5 1  -1 0.5 1  -0.25 0.5 1  -0.25 -0.5 1   0.25 -0.5 1  1 -0.5 1  0.25 0.5 1]",
       6.0 - 0.75 - 0.375},
      // Faces of a mesh: an L and a square with a hole, sharing points.
      {"PointsGeneralPolygons [1 2] [6 4 4] [0 1 2 3 4 5  6 7 8 9  10 11 12 13] \"P\" ["
       "-2 -2 1  0 -2 1  0 -1 1  -1 -1 1  -1 0 1  -2 0 1 "
       " 0 0 1  2 0 1  2 2 1  0 2 1   0.5 0.5 1  1.5 0.5 1  1.5 1.5 1  0.5 1.5 1]",
       3.0 + 4.0 - 1.0},
      {"PointsPolygons [6] [0 1 2 3 4 5] \"P\" [-1 -1 1  1 -1 1  1 0 1  0 0 1  0 1 1  -1 1 1]", 3.0},
  };
  for (const Case& c : cases) {
    Rendered r = RenderQuietly(View() + c.geometry + "\nWorldEnd\n");
    EXPECT_NEAR(Area(r), c.area, 0.005 * c.area + 0.005) << c.geometry;
  }
}

TEST(Polygons, TheLShapesNotchAndTheSquaresHoleStayEmpty) {
  Rendered l = RenderQuietly(View() + "Polygon \"P\" [-1 -1 1  1 -1 1  1 0 1  0 0 1  0 1 1  -1 1 1]\nWorldEnd\n");
  // Pixel (40, 24) is at (0.53, 0.53): the notch; (24, 40) at (-0.47, -0.47).
  EXPECT_EQ(l.image.At(40, 24)[3], 0.f);
  EXPECT_EQ(l.image.At(24, 40)[3], 1.f);
  EXPECT_EQ(l.image.At(40, 40)[3], 1.f);
  EXPECT_EQ(l.image.At(24, 24)[3], 1.f);
  Rendered h = RenderQuietly(View() +
                             "GeneralPolygon [4 4] \"P\" [-1.5 -1.5 1  1.5 -1.5 1  1.5 1.5 1  -1.5 1.5 1 "
                             " -0.5 -0.5 1  -0.5 0.5 1  0.5 0.5 1  0.5 -0.5 1]\nWorldEnd\n");
  for (int y = 25; y < 39; ++y)
    for (int x = 25; x < 39; ++x) ASSERT_EQ(h.image.At(x, y)[3], 0.f) << x << "," << y;
  EXPECT_EQ(h.image.At(12, 32)[3], 1.f);
  EXPECT_EQ(h.image.At(50, 32)[3], 1.f);
}

// Cs linear in x and y reproduces exactly on any triangulation; vertex and
// facevarying ones are the same per point here, uniform ones per face.
TEST(Polygons, PerVertexColoursInterpolateOnTheTriangles) {
  const double xy[6][2] = {{-1, -1}, {1, -1}, {1, 0}, {0, 0}, {0, 1}, {-1, 1}};
  std::string P, Cs;
  for (const auto& p : xy) {
    P += std::to_string(p[0]) + " " + std::to_string(p[1]) + " 1 ";
    Cs += std::to_string((p[0] + 1) / 2) + " " + std::to_string((p[1] + 1) / 2) + " 0.5 ";
  }
  for (const char* cls : {"varying", "vertex", "facevarying"}) {
    Rendered r = RenderQuietly(View() + "ShadingInterpolation \"smooth\"\nPolygon \"P\" [" + P + "] \"" + cls +
                               " color Cs\" [" + Cs + "]\nWorldEnd\n");
    int checked = 0;
    for (int py = 0; py < 64; ++py)
      for (int px = 0; px < 64; ++px) {
        const double x = PixelX(px), y = PixelY(py);
        // Pixels wholly inside the L, a pixel clear of its edges.
        const double m = 1.5 / 16;
        const bool inside = x > -1 + m && x < 1 - m && y > -1 + m && y < 1 - m && !(x > -m && y > -m);
        if (!inside) continue;
        ++checked;
        const float* c = r.image.At(px, py);
        ASSERT_NEAR(c[0], (x + 1) / 2, 2e-3) << cls << " " << px << "," << py;
        ASSERT_NEAR(c[1], (y + 1) / 2, 2e-3) << cls << " " << px << "," << py;
        ASSERT_NEAR(c[2], 0.5, 1e-4);
      }
    EXPECT_GT(checked, 500) << cls;
  }
  Rendered u = RenderQuietly(View() +
                             "PointsGeneralPolygons [1 2] [4 4 4] [0 1 2 3  4 5 6 7  8 9 10 11] \"P\" ["
                             "-2 -2 1  -0.5 -2 1  -0.5 -0.5 1  -2 -0.5 1 "
                             " 0 0 1  2 0 1  2 2 1  0 2 1   0.5 0.5 1  1.5 0.5 1  1.5 1.5 1  0.5 1.5 1]"
                             " \"uniform color Cs\" [1 0 0  0 0 1]\nWorldEnd\n");
  EXPECT_EQ(u.image.At(8, 56)[0], 1.f);
  EXPECT_EQ(u.image.At(8, 56)[2], 0.f);
  EXPECT_EQ(u.image.At(40, 24)[2], 1.f);
  EXPECT_EQ(u.image.At(40, 24)[0], 0.f);
  EXPECT_EQ(u.image.At(48, 16)[3], 0.f);  // in the hole
}

// Degenerate faces are skipped with one warning for the request; the other
// faces of the mesh still render, and nothing crashes.
TEST(Polygons, DegenerateFacesAreSkippedWithOneWarning) {
  // (Counts that do not match "P" are the front end's errors.)
  const char* bad[] = {
      "Polygon \"P\" [0 0 1  1 0 1  2 0 1]",                     // collinear
      "Polygon \"P\" [0 0 1  0 0 1  0 0 1  0 0 1]",              // one point
      "GeneralPolygon [4 3] \"P\" [0 0 1  1 0 1  1 0 1  0 0 1  0 0 1  1 1 1  0 1 1]",  // a boundary of no area
      "PointsGeneralPolygons [1 0] [3] [0 1 2] \"P\" [0 0 1  1 0 1  0 1 1]",  // a face of no loops
      "PointsPolygons [2 3] [0 1  0 1 2] \"P\" [0 0 1  1 0 1  0 1 1]",        // a face of 2 vertices
  };
  for (const char* g : bad) {
    Rec rec;
    Rendered r = RenderRib(View() + g + "\nWorldEnd\n");
    EXPECT_TRUE(r.error.empty()) << r.error;
    ASSERT_EQ(rec.rec.messages.size(), 1u) << g;
    EXPECT_NE(rec.rec.messages[0].find("skipped"), std::string::npos) << rec.rec.messages[0];
  }
  // The good face of a mesh with a bad one renders: a unit right triangle.
  Rec rec;
  Rendered r = RenderRib(View() + "PointsPolygons [3 3] [0 1 2  0 1 3] \"P\" [0 0 1  1 0 1  0 1 1  2 0 1]\nWorldEnd\n");
  EXPECT_EQ(rec.rec.messages.size(), 1u);
  EXPECT_NEAR(Area(r), 0.5, 0.01);
}

// Self-touching and self-crossing loops, repeated points, a hole outside
// the boundary: triangles or nothing, never a crash or a hang.
TEST(Polygons, TheTriangulatorSurvivesBadLoops) {
  auto pts = [](std::initializer_list<double> xy) {
    std::vector<DVec3> p;
    for (auto it = xy.begin(); it != xy.end(); it += 2) p.emplace_back(it[0], it[1], 0);
    return p;
  };
  std::vector<std::array<int, 3>> tris;
  // A bowtie (no net area: refused) and a crossing loop with some.
  EXPECT_FALSE(TriangulateLoops(pts({0, 0, 1, 1, 1, 0, 0, 1}), {4}, tris));
  EXPECT_TRUE(TriangulateLoops(pts({0, 0, 2, 0, 2, 2, 1, -1, 0, 2}), {5}, tris));
  for (auto& t : tris)
    for (int i : t) EXPECT_TRUE(i >= 0 && i < 5);
  tris.clear();
  // Repeated and collinear points in a square: two triangles of total area 1.
  auto p = pts({0, 0, 0.5, 0, 0.5, 0, 1, 0, 1, 1, 1, 1, 0, 1, 0, 0.5});
  ASSERT_TRUE(TriangulateLoops(p, {8}, tris));
  double area = 0;
  for (auto& t : tris) area += 0.5 * glm::length(glm::cross(p[size_t(t[1])] - p[size_t(t[0])], p[size_t(t[2])] - p[size_t(t[0])]));
  EXPECT_NEAR(area, 1.0, 1e-12);
  tris.clear();
  // A hole outside, a hole touching the boundary at a vertex.
  EXPECT_TRUE(TriangulateLoops(pts({0, 0, 4, 0, 4, 4, 0, 4, 6, 1, 7, 1, 7, 2}), {4, 3}, tris));
  tris.clear();
  EXPECT_TRUE(TriangulateLoops(pts({0, 0, 4, 0, 4, 4, 0, 4, 4, 2, 3, 1, 3, 3}), {4, 3}, tris));
  area = 0;
  p = pts({0, 0, 4, 0, 4, 4, 0, 4, 4, 2, 3, 1, 3, 3});
  for (auto& t : tris) area += 0.5 * glm::length(glm::cross(p[size_t(t[1])] - p[size_t(t[0])], p[size_t(t[2])] - p[size_t(t[0])]));
  EXPECT_NEAR(area, 16 - 1, 1e-9);
  tris.clear();
  EXPECT_FALSE(TriangulateLoops(pts({0, 0, 1, 1, 2, 2}), {3}, tris));
  EXPECT_FALSE(TriangulateLoops(pts({0, 0, 1, 1}), {2}, tris));
  EXPECT_FALSE(TriangulateLoops(pts({0, 0, NAN, 1, 2, 2}), {3}, tris));
  EXPECT_TRUE(tris.empty());
}

}  // namespace
}  // namespace shl::reyes
