// Geometry against closed forms: polygons with holes and non-convex faces,
// bicubic patches in every basis, patch meshes, NuPatch, and primitive
// variables carried onto the grids.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/reyes/bicubic.h"
#include "renderer/reyes/nupatch.h"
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

// A mesh of triangles smaller than a pixel covers its area without cracks
// or double counting, flat on to the camera and at a grazing angle.
TEST(Polygons, AFineTriangleMeshCoversItsAreaWithoutCracks) {
  const int n = 90;  // 90x90 cells of 1/30 unit: 0.53 pixel a side
  std::string P, counts, idx;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) P += std::to_string(-1.5 + 3.0 * i / n) + " " + std::to_string(-1.5 + 3.0 * j / n) + " 0 ";
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      counts += "3 3 ";
      idx += std::to_string(a) + " " + std::to_string(a + 1) + " " + std::to_string(a + n + 2) + " " + std::to_string(a) +
             " " + std::to_string(a + n + 2) + " " + std::to_string(a + n + 1) + " ";
    }
  const std::string mesh = "PointsPolygons [" + counts + "] [" + idx + "] \"P\" [" + P + "]\nWorldEnd\n";
  Rendered flat = RenderQuietly(View() + "Translate 0 0 2\n" + mesh);
  EXPECT_NEAR(Area(flat), 9.0, 0.005);
  int holes = 0;
  for (int y = 10; y < 54; ++y)
    for (int x = 10; x < 54; ++x) holes += flat.image.At(x, y)[3] < 1 - 1e-5f;
  EXPECT_EQ(holes, 0);
  Rendered tilted = RenderQuietly(View() + "Translate 0 0 2\nRotate 60 1 0 0\n" + mesh);
  EXPECT_NEAR(Area(tilted), 9.0 * 0.5, 0.01);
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

// Random star-shaped polygons (simple, often very non-convex), some with a
// small square hole at the centre and some tilted out of the xy plane: the
// triangles tile exactly the polygon's area, each wound as the polygon.
TEST(Polygons, TheTriangulatorTilesRandomStarShapedPolygonsExactly) {
  uint64_t state = 12345;
  auto rnd = [&]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53);
  };
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 5 + int(rnd() * 40);
    const bool hole = trial % 3 == 0;
    std::vector<DVec3> p;
    double area = 0;
    std::vector<double> angles(static_cast<size_t>(n));
    for (int k = 0; k < n; ++k) angles[size_t(k)] = (k + 0.1 + 0.8 * rnd()) * 2 * kPi / n;
    for (int k = 0; k < n; ++k) {
      const double r = (hole ? 0.5 : 0.05) + rnd();
      p.emplace_back(r * std::cos(angles[size_t(k)]), r * std::sin(angles[size_t(k)]), 0);
    }
    for (int k = 0; k < n; ++k) area += 0.5 * (p[size_t(k)].x * p[size_t((k + 1) % n)].y - p[size_t((k + 1) % n)].x * p[size_t(k)].y);
    std::vector<int> sizes = {n};
    if (hole) {
      const double h = 0.1;  // inside every star of radius 0.5 or more
      for (const auto& q : {DVec3(-h, -h, 0), DVec3(h, -h, 0), DVec3(h, h, 0), DVec3(-h, h, 0)}) p.push_back(q);
      sizes.push_back(4);
      area -= 4 * h * h;
    }
    // Tilt the plane: the triangulation works in the best-fit plane.
    const DVec3 ax = glm::normalize(DVec3(1, 0.3, 0.5)), ay = glm::normalize(glm::cross(DVec3(-0.2, 0.4, 1), ax));
    if (trial % 2)
      for (DVec3& q : p) q = q.x * ax + q.y * ay + DVec3(3, -1, 2);
    const DVec3 normal = trial % 2 ? glm::cross(ax, ay) : DVec3(0, 0, 1);
    std::vector<std::array<int, 3>> tris;
    ASSERT_TRUE(TriangulateLoops(p, sizes, tris)) << trial;
    double sum = 0;
    for (const auto& t : tris) {
      const double a = 0.5 * glm::dot(glm::cross(p[size_t(t[1])] - p[size_t(t[0])], p[size_t(t[2])] - p[size_t(t[0])]), normal);
      ASSERT_GT(a, -1e-12) << trial;
      sum += a;
    }
    ASSERT_NEAR(sum, area, 1e-9) << trial << " n " << n << (hole ? " with a hole" : "");
  }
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

// Sixteen points "x y z" of a patch whose coordinates are separable:
// x(u) = sum gx[k] * basis, y(v) likewise, z constant 1, where one[k] is the
// basis' geometry of the constant 1.
std::string SeparablePatch(const double gx[4], const double gy[4], const double one[4]) {
  std::string p;
  for (int l = 0; l < 4; ++l)
    for (int k = 0; k < 4; ++k)
      p += std::to_string(gx[k] * one[l]) + " " + std::to_string(one[k] * gy[l]) + " " + std::to_string(one[k] * one[l]) +
           "  ";
  return p;
}

// A flat square from -1 to 1 in every standard basis and an explicit
// matrix: each covers its 4 units^2 (b-spline and catmull-rom control points
// run one step beyond, as those curves span only the middle segment).
TEST(Patches, BicubicPatchesInEveryBasisCoverTheirSquare) {
  struct Case {
    std::string basis;
    double g[4], one[4];
  } cases[] = {
      {"\"bezier\" 3 \"bezier\" 3", {-1, -1. / 3, 1. / 3, 1}, {1, 1, 1, 1}},
      {"\"b-spline\" 1 \"b-spline\" 1", {-3, -1, 1, 3}, {1, 1, 1, 1}},
      {"\"catmull-rom\" 1 \"catmull-rom\" 1", {-3, -1, 1, 3}, {1, 1, 1, 1}},
      {"\"hermite\" 2 \"hermite\" 2", {-1, 2, 1, 2}, {1, 0, 1, 0}},  // P0 R0 P1 R1
      {"\"power\" 4 \"power\" 4", {0, 0, 2, -1}, {0, 0, 0, 1}},     // t^3 t^2 t 1
      // The Bezier matrix spelled out.
      {"[-1 3 -3 1  3 -6 3 0  -3 3 0 0  1 0 0 0] 3 [-1 3 -3 1  3 -6 3 0  -3 3 0 0  1 0 0 0] 3",
       {-1, -1. / 3, 1. / 3, 1}, {1, 1, 1, 1}},
  };
  for (const Case& c : cases) {
    const std::string rib = View() + "Basis " + c.basis + "\nTranslate 0 0 2\nPatch \"bicubic\" \"P\" [" +
                            SeparablePatch(c.g, c.g, c.one) + "]\nWorldEnd\n";
    Rendered r = RenderQuietly(rib);
    EXPECT_NEAR(Area(r), 4.0, 0.01) << c.basis;
    EXPECT_EQ(r.image.At(16, 16)[3], 1.f) << c.basis;
    EXPECT_EQ(r.image.At(15, 15)[3], 0.f) << c.basis;
  }
  // The default basis is bezier.
  Rendered r = RenderQuietly(View() + "Translate 0 0 2\nPatch \"bicubic\" \"P\" [" +
                             SeparablePatch(cases[0].g, cases[0].g, cases[0].one) + "]\nWorldEnd\n");
  EXPECT_NEAR(Area(r), 4.0, 0.01);
}

// A rational bicubic Bezier patch ("Pw"): the quadratic quarter-circle arc
// raised to degree 3 in u, the radius from 0 to R in v, covers a quarter
// disk exactly; the same points without weights do not.
TEST(Patches, RationalBicubicPatchesAreExact) {
  const double R = 1.5, w1 = std::sqrt(0.5);
  // Degree elevation of (1,0) w 1, (1,1) w w1, (0,1) w 1, in homogeneous form.
  const glm::dvec3 arc[4] = {{1, 0, 1}, {(1 + 2 * w1) / 3, 2 * w1 / 3, (1 + 2 * w1) / 3},
                             {2 * w1 / 3, (1 + 2 * w1) / 3, (1 + 2 * w1) / 3}, {0, 1, 1}};
  std::string Pw, P;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const double r = R * j / 3, w = arc[i].z;
      Pw += std::to_string(r * arc[i].x) + " " + std::to_string(r * arc[i].y) + " " + std::to_string(w) + " " +
            std::to_string(w) + "  ";
      P += std::to_string(r * arc[i].x / w) + " " + std::to_string(r * arc[i].y / w) + " 1  ";
    }
  Rendered exact = RenderQuietly(View() + "Patch \"bicubic\" \"Pw\" [" + Pw + "]\nWorldEnd\n");
  EXPECT_NEAR(Area(exact), kPi * R * R / 4, 0.004 * kPi * R * R / 4);
  Rendered polynomial = RenderQuietly(View() + "Patch \"bicubic\" \"P\" [" + P + "]\nWorldEnd\n");
  EXPECT_GT(std::abs(Area(polynomial) - kPi * R * R / 4), 0.01);
}

// The uniform cubic B-spline basis functions, written out (not through a
// basis matrix as the renderer does).
void BSplineWeights(double t, double w[4]) {
  w[0] = (1 - t) * (1 - t) * (1 - t) / 6;
  w[1] = (3 * t * t * t - 6 * t * t + 4) / 6;
  w[2] = (-3 * t * t * t + 3 * t * t + 3 * t + 1) / 6;
  w[3] = t * t * t / 6;
}

// A b-spline patch mesh of a bump (with a vertex colour) seen at a grazing
// angle against a fine PointsPolygons tessellation of the same surface
// evaluated here: the same silhouette and colours.
TEST(Patches, ABSplinePatchMeshMatchesAFineTessellationOfItself) {
  const int n = 7;  // 7x7 control points, step 1: 4x4 patches
  std::vector<DVec3> ctrl;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = -1.8 + 0.6 * i, y = -1.8 + 0.6 * j;
      ctrl.emplace_back(x, y, 1.6 * std::exp(-2 * ((x - 0.3) * (x - 0.3) + y * y)));
    }
  std::string P, Cs;
  for (const DVec3& c : ctrl) {
    P += std::to_string(c.x) + " " + std::to_string(c.y) + " " + std::to_string(c.z) + "  ";
    Cs += std::to_string(c.z / 1.6) + " 0.5 " + std::to_string(1 - c.z / 1.6) + "  ";
  }
  auto eval = [&](double s, double t, double* colour) {
    const int pu = std::min(3, int(s)), pv = std::min(3, int(t));
    double wu[4], wv[4];
    BSplineWeights(s - pu, wu);
    BSplineWeights(t - pv, wv);
    DVec3 p(0);
    for (int l = 0; l < 4; ++l)
      for (int k = 0; k < 4; ++k) p += wu[k] * wv[l] * ctrl[size_t((pv + l) * n + pu + k)];
    *colour = p.z / 1.6;  // the colour is affine in z, as its control values are
    return p;
  };
  const int m = 64;
  std::string tp, tc, counts, idx;
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= m; ++i) {
      double c;
      const DVec3 p = eval(4.0 * i / m, 4.0 * j / m, &c);
      tp += std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "  ";
      tc += std::to_string(c) + " 0.5 " + std::to_string(1 - c) + "  ";
    }
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i) {
      const int a = j * (m + 1) + i;
      counts += "4 ";
      idx += std::to_string(a) + " " + std::to_string(a + 1) + " " + std::to_string(a + m + 2) + " " +
             std::to_string(a + m + 1) + " ";
    }
  const std::string view = View(96) + "ShadingInterpolation \"smooth\"\nTranslate 0 -0.5 5\nRotate -65 1 0 0\n";
  Rendered mesh = RenderQuietly(view + "Basis \"b-spline\" 1 \"b-spline\" 1\nPatchMesh \"bicubic\" 7 \"nonperiodic\" 7 "
                                       "\"nonperiodic\" \"P\" [" + P + "] \"vertex color Cs\" [" + Cs + "]\nWorldEnd\n");
  if (const char* dump = std::getenv("GEOM_DUMP")) {
    std::ofstream(std::string(dump) + "/bump_mesh.rib") << view + "Basis \"b-spline\" 1 \"b-spline\" 1\nPatchMesh \"bicubic\" 7 \"nonperiodic\" 7 \"nonperiodic\" \"P\" [" + P + "] \"vertex color Cs\" [" + Cs + "]\nWorldEnd\n";
  }
  Rendered fine = RenderQuietly(view + "PointsPolygons [" + counts + "] [" + idx + "] \"P\" [" + tp +
                                "] \"vertex color Cs\" [" + tc + "]\nWorldEnd\n");
  ASSERT_EQ(mesh.image.pixels.size(), fine.image.pixels.size());
  const double covered = ChannelSum(fine.image, 3);
  double alphaDiff = 0, colourDiff = 0;
  int both = 0;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 96; ++x) {
      const float *a = mesh.image.At(x, y), *b = fine.image.At(x, y);
      alphaDiff += std::abs(a[3] - b[3]);
      if (a[3] == 1 && b[3] == 1) ++both, colourDiff += std::abs(a[0] - b[0]);
    }
  EXPECT_GT(covered, 1500);
  EXPECT_LT(alphaDiff, 0.004 * covered);
  EXPECT_GT(both, 1200);
  EXPECT_LT(colourDiff / both, 0.002);  // mean; pixels where the bump hides a slope differ most
}

// A periodic b-spline ring of eight points closes: seen side-on with only
// its front faces, the seam (facing the camera) leaves no gap, and the
// width is the curve's own; nonperiodic, the same points leave one open.
TEST(Patches, PeriodicWrapClosesACylinder) {
  std::string P;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 8; ++i) {
      // The seam, between the last point and the first, faces the camera (-z).
      const double a = -kPi / 2 + (i + 0.5 - 4) * kPi / 4;
      P += std::to_string(1.5 * std::cos(a)) + " " + std::to_string(-1.5 + j) + " " + std::to_string(1.5 * std::sin(a)) + "  ";
    }
  // The periodic curve's extent in x: its control polygon's b-spline,
  // evaluated densely here.
  double xMax = 0;
  for (int seg = 0; seg < 8; ++seg)
    for (int k = 0; k <= 100; ++k) {
      double w[4];
      BSplineWeights(k / 100.0, w);
      double x = 0;
      for (int c = 0; c < 4; ++c) x += w[c] * 1.5 * std::cos(-kPi / 2 + (((seg + c) % 8) + 0.5 - 4) * kPi / 4);
      xMax = std::max(xMax, x);
    }
  auto render = [&](const char* wrap) {
    return RenderQuietly(View() + "Sides 1\nTranslate 0 0 4\nBasis \"b-spline\" 1 \"b-spline\" 1\nPatchMesh \"bicubic\" 8 \"" +
                         std::string(wrap) + "\" 4 \"nonperiodic\" \"P\" [" + P + "]\nWorldEnd\n");
  };
  Rendered closed = render("periodic");
  EXPECT_NEAR(Area(closed), 2 * xMax * 1.0, 0.01 * 2 * xMax);
  for (int y = 26; y < 38; ++y) EXPECT_EQ(closed.image.At(32, y)[3], 1.f) << y;  // the seam's column
  Rendered open = render("nonperiodic");
  EXPECT_EQ(open.image.At(32, 32)[3], 0.f);
}

TEST(Patches, BilinearPatchMeshesWrapAndCarryVaryingColours) {
  // A 3x2 mesh of 2x1 patches over [-1.5,1.5]x[-1,1] with colours per point.
  Rendered r = RenderQuietly(View() + "ShadingInterpolation \"smooth\"\nPatchMesh \"bilinear\" 3 \"nonperiodic\" 2 \"nonperiodic\" "
                             "\"P\" [-1.5 -1 1  0 -1 1  1.5 -1 1  -1.5 1 1  0 1 1  1.5 1 1] "
                             "\"varying color Cs\" [0 0 0  0.5 0 0  1 0 0  0 1 0  0.5 1 0  1 1 0]\nWorldEnd\n");
  EXPECT_NEAR(Area(r), 6.0, 0.02);
  for (int px : {12, 24, 40, 52}) {
    const double x = PixelX(px), y = PixelY(30);
    EXPECT_NEAR(r.image.At(px, 30)[0], (x + 1.5) / 3, 2e-3);
    EXPECT_NEAR(r.image.At(px, 30)[1], (y + 1) / 2, 2e-3);
  }
  // Periodic in u: four points around a square tube make four patches.
  Rendered tube = RenderQuietly(View() + "Translate 0 0 4\nRotate 90 1 0 0\nPatchMesh \"bilinear\" 4 \"periodic\" 2 \"nonperiodic\" "
                                "\"P\" [-1 -1 -1  1 -1 -1  1 1 -1  -1 1 -1   -1 -1 1  1 -1 1  1 1 1  -1 1 1]\nWorldEnd\n");
  EXPECT_NEAR(Area(tube), 4.0, 0.02);  // seen side-on: a 2x2 square
}

// The front end refuses counts that do not fit the basis; the patch
// builders still check everything themselves (one error, no patches).
TEST(Patches, CountsThatDoNotFitAreRefusedByTheBuilders) {
  auto points = [](int n) {
    ri::ParamList params;
    ri::Param& p = params.Add("P", ri::Declaration{ri::StorageClass::Vertex, ri::ParamType::Point});
    for (int i = 0; i < n * 3; ++i) p.floats.push_back(float(i % 7));
    return params;
  };
  Attributes at;
  struct Case {
    const char* type;
    int nu;
    const char* uWrap;
    int nv, points;
  } cases[] = {
      {"bicubic", 5, "nonperiodic", 4, 20},  // (5 - 4) % 3 != 0
      {"bicubic", 7, "periodic", 4, 28},     // 7 % 3 != 0
      {"bicubic", 4, "nonperiodic", 4, 15},  // too few points
      {"trilinear", 2, "nonperiodic", 2, 4},
      {"bilinear", 2, "sometimes", 2, 4},
      {"bilinear", 1, "nonperiodic", 2, 2},
      {"bilinear", 1 << 30, "nonperiodic", 1 << 30, 4},  // absurd counts: refused before allocating
  };
  for (const Case& c : cases) {
    PatchMeshResult r = MakePatchMesh(c.type, c.nu, c.uWrap, c.nv, "nonperiodic", points(c.points), at);
    EXPECT_FALSE(r.error.empty()) << c.type << " " << c.nu;
    EXPECT_TRUE(r.patches.empty());
  }
  ri::ParamList ok = points(16);
  ri::Param& cs = ok.Add("Cs", ri::Declaration{ri::StorageClass::Varying, ri::ParamType::Color});
  cs.floats.assign(3 * 3, 0.5f);  // varying needs 4 corners
  EXPECT_NE(MakePatchMesh("bicubic", 4, "nonperiodic", 4, "nonperiodic", ok, at).error.find("\"Cs\""), std::string::npos);
  cs.floats.assign(4 * 3, 0.5f);
  EXPECT_EQ(MakePatchMesh("bicubic", 4, "nonperiodic", 4, "nonperiodic", ok, at).patches.size(), 1u);
  at.uStep = 0;
  EXPECT_FALSE(MakePatchMesh("bicubic", 4, "nonperiodic", 4, "nonperiodic", ok, at).error.empty());
}

// Homogeneous control points "x*w y*w z*w w" of a rational quadratic
// quarter circle of radius r at height z (a standard NURBS arc), in the
// plane of axes a (from) and b (to).
std::string QuarterArc(double r, double z, bool xz) {
  const double w = std::sqrt(0.5);
  const double pts[3][3] = {{r, 0, z}, {r, r, z}, {0, r, z}};
  const double ws[3] = {1, w, 1};
  std::string out;
  for (int i = 0; i < 3; ++i) {
    double x = pts[i][0], y = pts[i][1], h = pts[i][2];
    if (xz) std::swap(y, h);  // the arc in x and z, extruded along y
    out += std::to_string(x * ws[i]) + " " + std::to_string(y * ws[i]) + " " + std::to_string(h * ws[i]) + " " +
           std::to_string(ws[i]) + "  ";
  }
  return out;
}

// A rational quarter disk (its centre a row of coincident points) covers
// pi r^2 / 4 exactly; weights of 1 (a parabola, not a circle) do not.
TEST(NuPatch, ARationalQuarterDiskCoversItsArea) {
  const double R = 1.5;
  const std::string centre = QuarterArc(0, 1, false);
  Rendered disk = RenderQuietly(View() + "NuPatch 3 3 [0 0 0 1 1 1] 0 1 2 2 [0 0 1 1] 0 1 \"Pw\" [" + centre +
                                QuarterArc(R, 1, false) + "]\nWorldEnd\n");
  EXPECT_NEAR(Area(disk), kPi * R * R / 4, 0.004 * kPi * R * R / 4);
  Rendered parabola = RenderQuietly(View() + "NuPatch 3 3 [0 0 0 1 1 1] 0 1 2 2 [0 0 1 1] 0 1 \"P\" [0 0 1  0 0 1  0 0 1  " +
                                    std::to_string(R) + " 0 1  " + std::to_string(R) + " " + std::to_string(R) + " 1  0 " +
                                    std::to_string(R) + " 1]\nWorldEnd\n");
  // The triangle to the chord and 2/3 of the triangle the chord makes with the middle point.
  EXPECT_NEAR(Area(parabola), R * R * 5 / 6, 0.01);
  // A sub-range: half the arc (umax 0.5 is 45 degrees by symmetry).
  Rendered half = RenderQuietly(View() + "NuPatch 3 3 [0 0 0 1 1 1] 0 0.5 2 2 [0 0 1 1] 0 1 \"Pw\" [" + centre +
                                QuarterArc(R, 1, false) + "]\nWorldEnd\n");
  EXPECT_NEAR(Area(half), kPi * R * R / 8, 0.004 * kPi * R * R / 8);
}

// The arc extruded along y is an exact quarter cylinder: seen along z under
// the default surface, 0.2 + 0.8 (N.I)^2 = 0.2 + 0.8 (1 - x^2 / r^2).
TEST(NuPatch, ARationalExtrusionIsAnExactCylinder) {
  const double R = 1.5;
  const std::string view = "Format 64 64 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -2 2 -2 2\n"
                           "PixelSamples 4 4\nPixelFilter \"box\" 1 1\nWorldBegin\nShadingInterpolation \"smooth\"\n"
                           "Translate -0.75 0 3\n";
  // Two knot spans in v (a middle knot) exercise the span pieces.
  Rendered r = RenderQuietly(view + "NuPatch 3 3 [0 0 0 1 1 1] 0 1 3 2 [0 0 0.5 1 1] 0 1 \"Pw\" [" + QuarterArc(R, -1, true) +
                             QuarterArc(R, 0, true) + QuarterArc(R, 1, true) + "]\nWorldEnd\n");
  EXPECT_NEAR(Area(r), 2 * R, 0.01 * 2 * R);
  int checked = 0;
  for (int py = 20; py < 44; ++py)
    for (int px = 20; px < 52; ++px) {
      const double x = PixelX(px) + 0.75;
      if (x > R - 0.15) continue;
      ++checked;
      ASSERT_NEAR(r.image.At(px, py)[0], 0.2 + 0.8 * (1 - x * x / (R * R)), 4e-3) << px << "," << py;
    }
  EXPECT_GT(checked, 400);
}

// TrimCurve keeps the part of a NuPatch inside its loops (odd winding):
// a diamond, and a square boundary with a rational circle as a hole.
TEST(NuPatch, TrimCurvesKeepTheInsideOfTheirLoops) {
  const std::string square = "NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 \"P\" [-1.5 -1.5 1  1.5 -1.5 1  -1.5 1.5 1  1.5 1.5 1]\n";
  Rendered plain = RenderQuietly(View() + square + "WorldEnd\n");
  EXPECT_NEAR(Area(plain), 9.0, 0.01);
  // Trimming is as fine as the micropolygons (pieces on a loop are kept or
  // dropped whole by their centre): a fine shading rate, and a diamond off
  // the grid of pieces (whose centres would otherwise lie on its edges).
  Rendered diamond = RenderQuietly(View() + "ShadingRate 0.25\nTrimCurve [1] [2] [0 0 1 2 3 4 4] [0] [4] [5] "
                                   "[0.813 0.513 0.213 0.513 0.813] [0.471 0.771 0.471 0.171 0.471] [1 1 1 1 1]\n" +
                                   square + "WorldEnd\n");
  EXPECT_NEAR(Area(diamond), 9 * 2 * 0.3 * 0.3, 0.015 * 9 * 0.18);
  std::string cu, cv, cw;
  const double dirs[9][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}, {1, 0}};
  for (int i = 0; i < 9; ++i) {
    const double w = i % 2 ? std::sqrt(0.5) : 1.0;
    cu += std::to_string((0.5 + 0.3 * dirs[i][0]) * w) + " ";
    cv += std::to_string((0.5 + 0.3 * dirs[i][1]) * w) + " ";
    cw += std::to_string(w) + " ";
  }
  Rendered holed = RenderQuietly(View() + "TrimCurve [1 1] [2 3] [0 0 1 2 3 4 4  0 0 0 1 1 2 2 3 3 4 4 4] [0 0] [4 4] [5 9] "
                                 "[0 1 1 0 0 " + cu + "] [0 0 1 1 0 " + cv + "] [1 1 1 1 1 " + cw + "]\n" + square + "WorldEnd\n");
  EXPECT_NEAR(Area(holed), 9 * (1 - kPi * 0.09), 0.01 * 9 * (1 - kPi * 0.09));
  EXPECT_EQ(holed.image.At(32, 32)[3], 0.f);  // the hole's centre
  // The trim is an attribute: it ends with its AttributeEnd.
  Rendered scoped = RenderQuietly(View() + "AttributeBegin\nTrimCurve [1] [2] [0 0 1 2 3 4 4] [0] [4] [5] "
                                  "[0.813 0.513 0.213 0.513 0.813] [0.471 0.771 0.471 0.171 0.471] [1 1 1 1 1]\n"
                                  "AttributeEnd\n" + square + "WorldEnd\n");
  EXPECT_NEAR(Area(scoped), 9.0, 0.01);
}

TEST(NuPatch, BadKnotsAndCountsAreOneError) {
  ri::ParamList params;
  ri::Param& P = params.Add("P", ri::Declaration{ri::StorageClass::Vertex, ri::ParamType::Point});
  P.floats.assign(4 * 3, 0.f);
  const float good[] = {0, 0, 1, 1}, shortKnots[] = {0, 0, 1}, decreasing[] = {0, 1, 0, 1};
  EXPECT_TRUE(MakeNuPatch(2, 2, good, 0, 1, 2, 2, good, 0, 1, params).error.empty());
  EXPECT_FALSE(MakeNuPatch(2, 2, shortKnots, 0, 1, 2, 2, good, 0, 1, params).error.empty());
  EXPECT_FALSE(MakeNuPatch(2, 2, decreasing, 0, 1, 2, 2, good, 0, 1, params).error.empty());
  EXPECT_FALSE(MakeNuPatch(2, 3, good, 0, 1, 2, 2, good, 0, 1, params).error.empty());   // order above n
  EXPECT_FALSE(MakeNuPatch(2, 2, good, 2, 3, 2, 2, good, 0, 1, params).error.empty());   // umin..umax outside
  EXPECT_FALSE(MakeNuPatch(3, 2, good, 0, 1, 2, 2, good, 0, 1, params).error.empty());   // P count
  ri::Param& cs = params.Add("Cs", ri::Declaration{ri::StorageClass::Varying, ri::ParamType::Color});
  cs.floats.assign(3 * 3, 1.f);
  EXPECT_NE(MakeNuPatch(2, 2, good, 0, 1, 2, 2, good, 0, 1, params).error.find("\"Cs\""), std::string::npos);
}

// User point, vector and normal variables reach the shader in camera
// space: a point given as P itself equals the camera-space position of the
// pixel (its screen x, y at depth 3); constant ones transform once.
TEST(PrimVars, PointsVectorsAndNormalsAreTransformedToCameraSpace) {
  std::ofstream(TestDir() + "showref.sl")
      << "surface showref(uniform float which = 0; varying point Pref = 0; varying vector Vref = 0;\n"
         "                varying normal Nref = 0; point Pc = 0) {\n"
         "  Oi = 1;\n"
         "  if (which == 0) Ci = color(xcomp(Pref), ycomp(Pref), zcomp(Pref));\n"
         "  else if (which == 1) Ci = color(xcomp(Vref), ycomp(Vref), zcomp(Vref));\n"
         "  else if (which == 2) Ci = color(xcomp(Nref), ycomp(Nref), zcomp(Nref));\n"
         "  else Ci = color(xcomp(Pc), ycomp(Pc), zcomp(Pc));\n}\n";
  const char* square = "-1 -1 0  1 -1 0  1 1 0  -1 1 0";
  auto render = [&](int which) {
    return RenderQuietly(
        "Format 64 64 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -2 2 -2 2\n"
        "PixelSamples 4 4\nPixelFilter \"box\" 1 1\nWorldBegin\nShadingInterpolation \"smooth\"\nSurface \"showref\" \"uniform float which\" " +
        std::to_string(which) + "\nTranslate 0.25 0.5 3\nRotate 30 0 0 1\nScale 0.8 0.6 1\nPolygon \"P\" [" + square +
        "] \"vertex point Pref\" [" + square + "] \"constant vector Vref\" [1 0 0] \"constant normal Nref\" [0 1 0]"
        " \"constant point Pc\" [0 0 0]\nWorldEnd\n");
  };
  Rendered p = render(0);
  int checked = 0;
  // The square's centre (0.25, 0.5) is pixel (36, 24); 6 pixels around it
  // are inside the rotated 1.6 x 1.2 rectangle.
  for (int py = 18; py < 30; ++py)
    for (int px = 30; px < 42; ++px) {
      ++checked;
      ASSERT_NEAR(p.image.At(px, py)[3], 1.f, 1e-6);
      // (jittered samples average a linear ramp to within 1/16 pixel of its centre)
      ASSERT_NEAR(p.image.At(px, py)[0], PixelX(px), 3e-3);
      ASSERT_NEAR(p.image.At(px, py)[1], PixelY(py), 3e-3);
      ASSERT_NEAR(p.image.At(px, py)[2], 3.0, 1e-4);
    }
  EXPECT_EQ(checked, 144);
  const double c = std::cos(kPi / 6), s = std::sin(kPi / 6);
  // (1,0,0) scaled by 0.8, rotated 30 degrees; the normal (0,1,0) through
  // the inverse transpose: scaled by 1/0.6, rotated.
  const double expected[3][3] = {{0.8 * c, 0.8 * s, 0}, {-s / 0.6, c / 0.6, 0}, {0.25, 0.5, 3}};
  for (int which = 1; which <= 3; ++which) {
    Rendered r = render(which);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.image.At(36, 24)[k], expected[which - 1][k], 1e-4) << which << " " << k;
  }
}

}  // namespace
}  // namespace shl::reyes
