// SubdivisionMesh against closed forms and against an independent
// OpenSubdiv uniform refinement: silhouettes of a cube cage (smooth, and
// with every edge infinitely sharp), holes, n-sided faces, vertex colours,
// face-varying s, and bad topology.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include "tests/unit/reyes/coverage.h"

namespace shl::reyes {
namespace {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

// The cube [-1,1]^3 as a cage of six outward quads.
const std::vector<int> kCubeCounts = {4, 4, 4, 4, 4, 4};
const std::vector<int> kCubeIndices = {0, 1, 3, 2, 2, 3, 5, 4, 4, 5, 7, 6, 6, 7, 1, 0, 1, 7, 5, 3, 6, 0, 2, 4};
const std::vector<float> kCubePoints = {-1, -1, 1, 1, -1, 1, -1, 1, 1, 1, 1, 1, -1, 1, -1, 1, 1, -1, -1, -1, -1, 1, -1, -1};
// The cube cage as a SubdivisionMesh with the given tags.
std::string CubeCage(const std::string& tags) {
  return "SubdivisionMesh \"catmull-clark\" [4 4 4 4 4 4] [0 1 3 2  2 3 5 4  4 5 7 6  6 7 1 0  1 7 5 3  6 0 2 4]\n  " +
         tags + "\n  \"P\" [-1 -1 1  1 -1 1  -1 1 1  1 1 1  -1 1 -1  1 1 -1  -1 -1 -1  1 -1 -1]\n";
}
// A view from a generic direction, so no silhouette edge is axis-aligned.
const char* kView = "Translate 0 0 5\nRotate 25 1 0 0\nRotate 30 0 1 0\n";

// Seen through kView (Rx(25) Ry(30) applied to the object) the view
// direction in object space is d = (sin b cos a, sin a, cos a cos b), and
// the cube [-1,1]^3 projects to 4 (|dx| + |dy| + |dz|).
double CubeArea() {
  const double a = 25 * kPi / 180, b = 30 * kPi / 180;
  return 4 * (std::sin(b) * std::cos(a) + std::sin(a) + std::cos(a) * std::cos(b));
}

// The mesh refined uniformly `level` times by OpenSubdiv, its vertices
// moved to their limit positions, as a PointsPolygons of quads: an
// independent approximation of the limit surface.
std::string RefinedCubeRib(int level, double* rMin, double* rMax) {
  Far::TopologyDescriptor desc;
  desc.numVertices = 8;
  desc.numFaces = 6;
  desc.numVertsPerFace = kCubeCounts.data();
  desc.vertIndicesPerFace = kCubeIndices.data();
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  std::unique_ptr<Far::TopologyRefiner> refiner(Factory::Create(desc, Factory::Options(Sdc::SCHEME_CATMARK)));
  Far::TopologyRefiner::UniformOptions uniform(level);
  uniform.fullTopologyInLastLevel = true;  // Limit() needs it
  refiner->RefineUniform(uniform);
  struct V {
    float p[3] = {0, 0, 0};
    void Clear() { p[0] = p[1] = p[2] = 0; }
    void AddWithWeight(const V& o, float w) {
      for (int k = 0; k < 3; ++k) p[k] += w * o.p[k];
    }
  };
  std::vector<V> verts(size_t(refiner->GetNumVerticesTotal()));
  for (int i = 0; i < 8; ++i) std::copy(&kCubePoints[size_t(i) * 3], &kCubePoints[size_t(i) * 3] + 3, verts[size_t(i)].p);
  Far::PrimvarRefiner primvar(*refiner);
  V* src = verts.data();
  for (int l = 1; l <= level; ++l) {
    V* dst = src + refiner->GetLevel(l - 1).GetNumVertices();
    primvar.Interpolate(l, src, dst);
    src = dst;
  }
  const Far::TopologyLevel& last = refiner->GetLevel(level);
  std::vector<V> limit(size_t(last.GetNumVertices()));
  V* out = limit.data();
  primvar.Limit(src, out);
  std::string counts = "[", indices = "[", points = "[";
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    counts += "4 ";
    for (int v : last.GetFaceVertices(f)) indices += std::to_string(v) + " ";
  }
  *rMin = 1e30, *rMax = 0;
  for (const V& v : limit) {
    for (float x : v.p) points += std::to_string(x) + " ";
    const double r = std::sqrt(double(v.p[0]) * v.p[0] + double(v.p[1]) * v.p[1] + double(v.p[2]) * v.p[2]);
    *rMin = std::min(*rMin, r), *rMax = std::max(*rMax, r);
  }
  return "PointsPolygons " + counts + "] " + indices + "] \"P\" " + points + "]\n";
}

// Renders geometry seen through view with the constant shader; a warning
// fails the render.
Rendered RenderScene(const std::string& geometry, const std::string& view = kView) {
  return RenderQuietly(Ortho128() + "WorldBegin\nSurface \"constant\"\n" + view + geometry + "WorldEnd\n");
}

TEST(Subdiv, ACubeCageIsAConvexBlobInsideTheCubeMatchingAUniformRefinement) {
  Rendered limit = RenderScene(CubeCage("[\"interpolateboundary\"] [0 0] [] []"));
  ASSERT_TRUE(limit.error.empty()) << limit.error;
  double rMin, rMax;
  Rendered refined = RenderScene(RefinedCubeRib(5, &rMin, &rMax));
  ASSERT_TRUE(refined.error.empty()) << refined.error;
  const double area = CoveredArea(limit.image);
  const double cubeArea = CubeArea();
  EXPECT_LT(area, cubeArea * 0.9);
  // The limit surface of a cube cage lies well inside the cube (and inside
  // its inscribed sphere: the face centres' limit points are nearer than
  // 1): convex, it holds the ball through its nearest limit points and is
  // held by the ball through its farthest ones, strictly between them.
  EXPECT_LT(rMax, 1.0);
  EXPECT_GT(area, kPi * rMin * rMin);
  EXPECT_LT(area, kPi * rMax * rMax);
  // Level 5: 6144 quads whose chords cut inside the limit by at most
  // about (1/32)^2 of the cage's size, below a pixel here.
  EXPECT_NEAR(area, CoveredArea(refined.image), 0.004 * area);
  double differing = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) differing += std::abs(limit.image.At(x, y)[3] - refined.image.At(x, y)[3]);
  EXPECT_LT(differing, 40.0);  // pixels' worth, along a silhouette of about 500 pixels
  // Convex: every row of the coverage is one run.
  for (int y = 0; y < 128; ++y) {
    int runs = 0;
    for (int x = 0; x < 128; ++x)
      if (limit.image.At(x, y)[3] > 0.5f && (x == 0 || limit.image.At(x - 1, y)[3] <= 0.5f)) ++runs;
    EXPECT_LE(runs, 1) << "row " << y;
  }
}

TEST(Subdiv, InfinitelySharpCreasesOnEveryEdgeGiveTheCubeItself) {
  // Every edge creased with sharpness 10 (infinite): the limit is the cube.
  Rendered r = RenderScene(CubeCage(
      "[\"crease\" \"crease\" \"crease\" \"crease\" \"crease\" \"crease\"] [5 1 5 1 2 1 2 1 2 1 2 1]\n"
      "  [0 1 3 2 0  4 5 7 6 4  0 6  1 7  2 4  3 5] [10 10 10 10 10 10]"));
  ASSERT_TRUE(r.error.empty()) << r.error;
  const double cubeArea = CubeArea();
  EXPECT_NEAR(CoveredArea(r.image), cubeArea, 0.004 * cubeArea);
}

// A SubdivisionMesh of n x n quads over (n+1)^2 points point(i, j).
template <class PointAt>
std::string GridMesh(int n, PointAt point, const std::string& tags, const std::string& extra = "") {
  std::string counts, indices, points;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      counts += "4 ";
      const int v = j * (n + 1) + i;
      indices += std::to_string(v) + " " + std::to_string(v + 1) + " " + std::to_string(v + n + 2) + " " +
                 std::to_string(v + n + 1) + " ";
    }
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const DVec3 p = point(i, j);
      points += std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + " ";
    }
  return "SubdivisionMesh \"catmull-clark\" [" + counts + "] [" + indices + "] " + tags + " \"P\" [" + points + "] " +
         extra + "\n";
}

// A flat 4x4 grid of unit quads over [-2,2]^2 (5x5 points): with
// interpolateboundary its limit is the square itself.
std::string GridRib(const std::string& tags, const std::string& extra = "") {
  return GridMesh(4, [](int i, int j) { return DVec3(i - 2, j - 2, 0); }, tags, extra);
}

TEST(Subdiv, AHoleTagRemovesItsFace) {
  const std::string view = "Translate 0 0 5\nScale 0.9 0.9 0.9\n";
  Rendered whole = RenderScene(GridRib("[\"interpolateboundary\"] [0 0] [] []"), view);
  ASSERT_TRUE(whole.error.empty()) << whole.error;
  EXPECT_NEAR(CoveredArea(whole.image), 16 * 0.81, 0.01);
  // Face 5 is (-1..0) x (-1..0), wholly inside.
  Rendered holed = RenderScene(GridRib("[\"interpolateboundary\" \"hole\"] [0 0 1 0] [5] []"), view);
  ASSERT_TRUE(holed.error.empty()) << holed.error;
  EXPECT_NEAR(CoveredArea(holed.image), 15 * 0.81, 0.01);
  EXPECT_EQ(holed.image.At(64 - 14, 64 + 14)[3], 0.f);  // the hole's centre, (-0.5, -0.5) * 0.9
  EXPECT_EQ(holed.image.At(64 + 14, 64 + 14)[3], 1.f);
  // Without interpolateboundary (RISpec's default) the boundary faces have
  // no limit surface: what remains is the limit of the inner 2x2 faces'
  // B-spline patches, (-1..1)^2.
  Rendered inner = RenderScene(GridRib("[] [] [] []"), view);
  ASSERT_TRUE(inner.error.empty()) << inner.error;
  EXPECT_NEAR(CoveredArea(inner.image), 4 * 0.81, 0.01);
}

TEST(Subdiv, TrianglesAndPentagonsTileTheirPolygonWithoutCracks) {
  // A square fanned into four triangles around its centre, and a regular
  // pentagon as one face: planar, boundaries interpolated, corners sharp
  // (the square's are in two faces, so they need the corner tag), so the
  // limit covers the polygon exactly.
  Rendered tris = RenderScene(
      "SubdivisionMesh \"catmull-clark\" [3 3 3 3] [0 1 4  1 2 4  2 3 4  3 0 4]\n"
      "  [\"interpolateboundary\" \"corner\"] [0 0 4 1] [0 1 2 3] [10]\n"
      "  \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0  0.2 0.1 0]\n",
      "Translate 0 0 5\n");
  ASSERT_TRUE(tris.error.empty()) << tris.error;
  EXPECT_NEAR(CoveredArea(tris.image), 4, 0.01);
  Rendered pentagon = RenderScene(
      "SubdivisionMesh \"catmull-clark\" [5] [0 1 2 3 4] [\"interpolateboundary\"] [0 0] [] []\n"
      "  \"P\" [1 0 0  0.309 0.951 0  -0.809 0.588 0  -0.809 -0.588 0  0.309 -0.951 0]\n",
      "Translate 0 0 5\n");
  ASSERT_TRUE(pentagon.error.empty()) << pentagon.error;
  EXPECT_NEAR(CoveredArea(pentagon.image), 2.5 * std::sin(2 * kPi / 5), 0.01);
  // No sample inside falls through a crack between the sub-faces.
  for (int y = 40; y < 88; ++y)
    for (int x = 40; x < 88; ++x) ASSERT_EQ(tris.image.At(x, y)[3], 1.f) << x << " " << y;
}

// Faces of very different sizes on a curved mesh dice at different rates;
// the finer face moves its extra edge vertices onto the coarser one's line,
// so no sample falls between them.
TEST(Subdiv, FacesDicedAtDifferentRatesMeetWithoutCracks) {
  // 9x9 points, x and y spaced geometrically (cells from 0.03 to 1.7
  // units), heights alternating +-0.6; seen obliquely, so the bumps bend
  // the edges on screen.
  std::vector<double> at = {0};
  for (int i = 0; i < 8; ++i) at.push_back(at.back() + 0.02 * std::pow(1.8, i));
  const std::string mesh = GridMesh(
      8,
      [&](int i, int j) {
        return DVec3(at[size_t(i)] / at.back() * 3.6 - 1.8, at[size_t(j)] / at.back() * 3.6 - 1.8, (i + j) % 2 ? -0.6 : 0.6);
      },
      "[\"interpolateboundary\"] [0 0] [] []");
  Rendered r = RenderQuietly(Ortho128() + "PixelSamples 8 8\nShadingRate 16\nWorldBegin\nSurface \"constant\"\n"
                             "Translate 0 0 5\nRotate 50 1 0 0\nScale 0.8 0.8 0.8\n" + mesh + "WorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  // Well inside the outline (its left end folds in tiny cells).
  int holes = 0;
  for (int y = 46; y < 82; ++y)
    for (int x = 30; x < 100; ++x) holes += r.image.At(x, y)[3] < 1.f;
  EXPECT_GT(r.image.At(64, 64)[3], 0.f);
  EXPECT_EQ(holes, 0);
}

TEST(Subdiv, VertexColoursAndFaceVaryingSAreInterpolatedOnTheLimitSurface) {
  const std::string view = "Translate 0 0 5\nScale 0.9 0.9 0.9\n";
  // Cs = x + 2 (a linear function of the points): the limit reproduces it
  // exactly on the flat grid; the constant shader shows Cs.
  std::string cs = "\"vertex color Cs\" [";
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) cs += std::to_string(0.25 * i) + " 0 0 ";
  Rendered r = RenderScene(GridRib("[\"interpolateboundary\"] [0 0] [] []", cs + "]"), view);
  ASSERT_TRUE(r.error.empty()) << r.error;
  for (int x : {20, 40, 64, 90, 110}) {
    const double objX = ((x + 0.5) / 32.0 - 2) / 0.9;
    EXPECT_NEAR(r.image.At(x, 64)[0], 0.25 * (objX + 2), 0.02) << x;
  }
  // Face-varying s: 0 on each face's left corners and 1 on its right ones,
  // values not shared between faces: each face is its own piece in
  // face-varying space, whose corners stay sharp, so s ramps 0..1 across
  // each face and jumps at the face edges.
  std::string s = "\"facevarying float s\" [";
  for (int f = 0; f < 16; ++f) s += "0 1 1 0 ";
  {
    std::ofstream(TestDir() + "shows.sl") << "surface shows() { Oi = Os; Ci = Os * color(s, 0, 0); }\n";
  }
  Rendered fv = RenderRib(Ortho128() + "WorldBegin\nSurface \"shows\"\n" + view +
                          GridRib("[\"interpolateboundary\"] [0 0] [] []", s + "]") + "WorldEnd\n");
  ASSERT_TRUE(fv.error.empty()) << fv.error;
  for (int x = 8; x < 120; x += 7) {
    const double objX = ((x + 0.5) / 32.0 - 2) / 0.9;
    const double within = objX + 2 - std::floor(objX + 2);
    if (within < 0.05 || within > 0.95) continue;  // pixels on a face edge mix both sides
    EXPECT_NEAR(fv.image.At(x, 64)[0], within, 0.02) << x;
  }
}

TEST(Subdiv, BadTopologyIsOneWarningAndTheMeshIsSkipped) {
  struct Case {
    const char* rib;
    const char* message;
  } cases[] = {
      {"SubdivisionMesh \"catmull-clark\" [2 4] [0 1  0 1 2 3] [] [] [] [] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]",
       "face 0 has 2 vertices (3 to 4095"},
      {"SubdivisionMesh \"catmull-clark\" [4] [0 1 2 3] [\"hole\"] [1 0] [3] [] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]",
       "a \"hole\" names face 3"},
      {"SubdivisionMesh \"loop\" [4] [0 1 2 3] [] [] [] [] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]",
       "the Loop scheme subdivides triangles only"},
      {"SubdivisionMesh \"sqrt3\" [3] [0 1 2] [] [] [] [] \"P\" [0 0 0 1 0 0 1 1 0]", "only \"catmull-clark\""},
      {"SubdivisionMesh \"catmull-clark\" [4] [0 1 2 3] [] [] [] [] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]",
       "no face has a limit surface"},
      {"SubdivisionMesh \"catmull-clark\" [4] [0 1 2 3] [\"crease\"] [2 1] [0 7] [2] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]",
       "a \"crease\" needs"},
  };
  for (const Case& c : cases) {
    sl::testing::Recorder rec;
    ScopedErrorHandler scope(&rec);
    Rendered r = RenderRib(Ortho128() + "WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n" + c.rib +
                           "\nTranslate 0 0 1\nPolygon \"P\" [-1 -1 0 1 -1 0 1 1 0 -1 1 0]\nWorldEnd\n");
    ASSERT_TRUE(r.error.empty()) << r.error;
    ASSERT_GE(rec.messages.size(), 1u) << c.rib;
    EXPECT_NE(rec.messages[0].find(c.message), std::string::npos) << rec.messages[0];
    EXPECT_NEAR(CoveredArea(r.image), 4, 0.01) << c.rib;  // the polygon after it still renders
  }
  // OpenSubdiv takes non-manifold meshes (three faces on an edge, a vertex
  // repeated in a face, a face twice): they render without a crash.
  Rendered r = RenderScene(
      "SubdivisionMesh \"catmull-clark\" [4 4 4 4 4] [0 1 2 3  1 0 4 5  0 1 6 7  0 1 2 3  0 4 4 5]\n"
      "  [\"interpolateboundary\"] [0 0] [] [] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0 1 -1 0 0 -1 0 0 0 1 1 0 1]\n",
      "Translate 0 0 5\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_GT(CoveredArea(r.image), 0);
}

}  // namespace
}  // namespace shl::reyes
