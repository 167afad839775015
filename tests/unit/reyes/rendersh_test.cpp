// A null-hider frame (a RenderSH bake) shades a polygon mesh's small faces
// as grids of the mesh's own vertices, each once (meshvertices.h), and
// bake3d's "interpolate" still bakes one point per face: the average of its
// patch corners, exactly as when every face is diced alone.
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ptc/ptcfile.h"
#include "renderer/reyes/renderer.h"
#include "renderer/ri/parser.h"
#include "tests/unit/reyes/reyestest.h"
#include "tests/unit/reyes/meshbake.h"

namespace shl::reyes {
namespace {

constexpr int kNx = 16, kNy = 12;
constexpr double kSide = 1.0 / 64;  // a face is a fifth of a micropolygon's side at ShadingRate 10

// kNx x kNy squares of side kSide on z = 1, two triangles each (a, b, c)
// and (a, c, d), with a per-vertex normal; `extra` appends parameters.
std::string Mesh(const std::string& extra = "") {
  std::string P, N;
  char buf[96];
  for (int j = 0; j <= kNy; ++j)
    for (int i = 0; i <= kNx; ++i) {
      std::snprintf(buf, sizeof buf, "%.9f %.9f 1 ", (i - 0.5 * kNx) * kSide, (j - 0.5 * kNy) * kSide);
      P += buf;
      N += "0 0 -1 ";
    }
  return TriangleGridMesh(kNx, kNy, P, N, extra);
}

// Renders a null-hider frame of the mesh with surface `shader` (written to
// the test folder from `source`) and returns the frame's report.
FrameReport RenderNull(const std::string& shader, const std::string& source, const std::string& extra = "") {
  std::ofstream(TestDir() + shader + ".sl") << source;
  const std::string rib =
      "Format 64 48 1\nScreenWindow -1 1 -0.75 0.75\nProjection \"orthographic\"\nShadingRate 10\n"
      "Hider \"null\"\nWorldBegin\nSurface \"" +
      shader + "\"\n" + Mesh(extra) + "WorldEnd\n";
  return RenderForReport(rib);
}

// A shader that bakes its point's x and y, with or without "interpolate".
std::string BakeXY(const std::string& file, bool interpolate, const std::string& more = "") {
  return "surface " + file + "() {\n  color c = color(xcomp(P), ycomp(P), 0);\n" + more + "  bake3d(\"" + TestDir() +
         file + ".ptc\", \"c\", P, N, \"c\", c" + (interpolate ? ", \"interpolate\", 1" : "") +
         ");\n  Ci = c;\n  Oi = 1;\n}\n";
}

struct BakedPoint {
  std::array<float, 3> p;
  float r;
  std::array<float, 2> c;
  bool operator<(const BakedPoint& o) const { return p < o.p; }
};

std::vector<BakedPoint> Load(const std::string& file) {
  auto cloud = LoadPtc(TestDir() + file + ".ptc");
  EXPECT_TRUE(cloud) << cloud.message();
  std::vector<BakedPoint> out;
  if (!cloud) return out;
  const int c = cloud->ChannelIndex("c");
  EXPECT_GE(c, 0);
  for (size_t i = 0; i < cloud->size(); ++i) {
    const Vec3& p = cloud->positions[i];
    const float* v = &cloud->channels[size_t(c)][i * 3];
    out.push_back({{p.x, p.y, p.z}, cloud->radii[i], {v[0], v[1]}});
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Each face's point where it is expected, from the mesh alone: a triangle
// (a, b, c) is the patch (a, b, c, c), so its point is (a + b + 2c) / 4
// and its radius half its longer patch diagonal, max(|c - a|, |c - b|) / 2.
std::vector<BakedPoint> Expected() {
  std::vector<BakedPoint> out;
  auto at = [](int i, int j) { return std::array<double, 2>{(i - 0.5 * kNx) * kSide, (j - 0.5 * kNy) * kSide}; };
  for (int j = 0; j < kNy; ++j)
    for (int i = 0; i < kNx; ++i) {
      const std::array<double, 2> a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      for (const auto& t : {std::array{a, b, c}, std::array{a, c, d}}) {
        const double x = (t[0][0] + t[1][0] + 2 * t[2][0]) / 4, y = (t[0][1] + t[1][1] + 2 * t[2][1]) / 4;
        const double r = 0.5 * std::max(std::hypot(t[2][0] - t[0][0], t[2][1] - t[0][1]),
                                        std::hypot(t[2][0] - t[1][0], t[2][1] - t[1][1]));
        out.push_back({{float(x), float(y), 1.f}, float(r), {float(x), float(y)}});
      }
    }
  std::sort(out.begin(), out.end());
  return out;
}

void ExpectSamePoints(const std::vector<BakedPoint>& got, const std::vector<BakedPoint>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[i].p[size_t(k)], want[i].p[size_t(k)], 1e-6) << i;
    EXPECT_NEAR(got[i].r, want[i].r, 1e-6) << i;
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(got[i].c[size_t(k)], want[i].c[size_t(k)], 1e-6) << i;
  }
}

// Grids finish in any order on several threads; the bake's file is the same
// bytes for any --threads (the registry writes its pieces in an order of
// their own content). A sphere over many buckets, baked without
// "interpolate" (grid points, shared edges baked twice).
TEST(RenderSHMesh, BakedFileIsTheSameForAnyThreadCount) {
  std::ofstream(TestDir() + "bakeorder.sl") << BakeXY("bakeorder", false);
  const std::string rib =
      "Format 64 48 1\nProjection \"perspective\" \"fov\" [40]\nShadingRate 2\n"
      "Option \"limits\" \"bucketsize\" [8 8]\nHider \"null\"\nWorldBegin\nTranslate 0 0 4\n"
      "Surface \"bakeorder\"\nSphere 1 -1 1 360\nWorldEnd\n";
  std::string files[3];
  for (int run = 0; run < 3; ++run) {
    ThreadLimit limit(run == 0 ? 1 : 2);
    EXPECT_GT(RenderForReport(rib).grids, 8);
    std::ifstream in(TestDir() + "bakeorder.ptc", std::ios::binary);
    files[run].assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(files[0].size(), 1000u);
  EXPECT_TRUE(files[1] == files[0]);
  EXPECT_TRUE(files[2] == files[0]);
}

TEST(RenderSHMesh, InterpolatedBakeOfSharedVerticesMatchesFacesAlone) {
  FrameReport shared = RenderNull("sharedBake", BakeXY("sharedBake", true));
  // A uniform variable differs per face, so the faces cannot share their
  // vertices: each is diced alone, the old way.
  const int faces = 2 * kNx * kNy;
  std::string zeros;
  for (int f = 0; f < faces; ++f) zeros += "0 ";
  FrameReport alone = RenderNull("aloneBake", BakeXY("aloneBake", true), " \"uniform float dummy\" [" + zeros + "]");
  EXPECT_EQ(alone.grids, faces);
  EXPECT_LE(shared.grids, 4);  // at most gridsize (256) faces a grid
  ExpectSamePoints(Load("sharedBake"), Expected());
  ExpectSamePoints(Load("aloneBake"), Expected());
}

TEST(RenderSHMesh, EachVertexIsShadedAboutOnce) {
  // Without "interpolate" bake3d bakes every shading point: the count.
  (void)RenderNull("pointsBake", BakeXY("pointsBake", false));
  const std::vector<BakedPoint> points = Load("pointsBake");
  const int vertices = (kNx + 1) * (kNy + 1), faces = 2 * kNx * kNy;
  // Every vertex at least once; more only where ranges of faces meet (a
  // range's vertices on its border are shaded in each range on them).
  EXPECT_GE(int(points.size()), vertices);
  EXPECT_LE(double(points.size()), 1.3 * vertices);
  EXPECT_LT(double(points.size()), 0.2 * 4 * faces);  // diced alone: four corners a face
  for (const BakedPoint& b : points) {
    EXPECT_NEAR(b.c[0], b.p[0], 1e-6);
    EXPECT_NEAR(std::remainder(b.p[0], float(kSide)), 0, 1e-6);  // a mesh point, not a face's inside
  }
}

TEST(RenderSHMesh, ShadersThatReadNeighboursDiceFacesAlone) {
  // area() takes differences along the grid, which a grid of vertices does not have.
  FrameReport report = RenderNull("areaBake", BakeXY("areaBake", true, "  float a = area(P);\n"));
  EXPECT_EQ(report.grids, 2 * kNx * kNy);
  ExpectSamePoints(Load("areaBake"), Expected());
  // u, v (and s, t, which are u, v here) differ per face at a shared point.
  report = RenderNull("uvBake", BakeXY("uvBake", true, "  c += 0 * (u + s);\n"));
  EXPECT_EQ(report.grids, 2 * kNx * kNy);
}

}  // namespace
}  // namespace shl::reyes
