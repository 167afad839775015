// RefineToCount and DisplaceAlongNormals (raytrace/meshrefine.h): exact
// counts, watertightness kept (every edge of a closed mesh on two
// triangles, Euler characteristic 2), the smooth edge curves (a refined
// octahedron with sphere normals approaches the sphere), determinism, and
// the meshrefine tool on the Stanford bunny at the thesis' Hektor size.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "raytrace/mesh.h"
#include "raytrace/meshrefine.h"

#include <unistd.h>

namespace shl {
namespace {

TriangleMesh Octahedron() {
  TriangleMesh m;
  m.positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.normals = m.positions;  // the unit sphere's normals
  m.indices = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  return m;
}

// Edge -> how many triangles use it.
std::map<std::pair<uint32_t, uint32_t>, int> EdgeUse(const TriangleMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> use;
  for (size_t t = 0; t < m.TriangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = m.indices[3 * t + k], b = m.indices[3 * t + (k + 1) % 3];
      if (a > b) std::swap(a, b);
      ++use[{a, b}];
    }
  return use;
}

TEST(MeshRefine, ClosedMeshReachesTheCountAndStaysWatertight) {
  const auto m = RefineToCount(Octahedron(), 1000);
  ASSERT_TRUE(bool(m)) << m.message();
  EXPECT_EQ(m->TriangleCount(), 1000u);
  const auto use = EdgeUse(*m);
  for (const auto& [edge, n] : use) ASSERT_EQ(n, 2) << edge.first << "-" << edge.second;
  // V - E + F of a sphere.
  EXPECT_EQ(int64_t(m->positions.size()) - int64_t(use.size()) + int64_t(m->TriangleCount()), 2);
  // Splits add two triangles at a time on a closed mesh: odd targets end one short.
  const auto odd = RefineToCount(Octahedron(), 1001);
  ASSERT_TRUE(bool(odd));
  EXPECT_EQ(odd->TriangleCount(), 1000u);
  // Winding kept: every face's normal points away from the centre.
  for (size_t t = 0; t < m->TriangleCount(); ++t) {
    const Vec3 a = m->positions[m->indices[3 * t]], b = m->positions[m->indices[3 * t + 1]],
               c = m->positions[m->indices[3 * t + 2]];
    ASSERT_GT(glm::dot(glm::cross(b - a, c - a), a + b + c), 0) << "triangle " << t;
  }
}

TEST(MeshRefine, NewVerticesFollowTheNormalsCurve) {
  // Flat splits would leave vertices at radius 0.707 (edge midpoints) and
  // lower; the PN curve of a 90-degree edge with the sphere's normals has its
  // midpoint at (a+b)/2 + (a+b)/8, radius 0.884, and later splits follow
  // smoother curves still.
  const auto m = RefineToCount(Octahedron(), 2048);
  ASSERT_TRUE(bool(m));
  double worst = 0;
  for (const Vec3& p : m->positions) worst = std::max(worst, std::abs(double(glm::length(p)) - 1));
  EXPECT_LT(worst, 0.2);
  // The first split: all edges are equally long, so the lowest indices win,
  // edge 0-2 = (1,0,0)-(0,1,0); its new vertex is the curve's midpoint.
  const auto one = RefineToCount(Octahedron(), 10);
  ASSERT_TRUE(bool(one));
  ASSERT_EQ(one->positions.size(), 7u);
  EXPECT_NEAR(one->positions[6].x, 0.625f, 1e-6f);
  EXPECT_NEAR(one->positions[6].y, 0.625f, 1e-6f);
  EXPECT_NEAR(one->positions[6].z, 0.f, 1e-6f);
  EXPECT_GT(worst, 0.0);  // not a sphere projection: a curve through the corners
}

TEST(MeshRefine, OpenMeshReachesOddCountsAndFlatStaysFlat) {
  const TriangleMesh plane = GroundPlane(Vec3(0), 1);
  const auto m = RefineToCount(plane, 101);
  ASSERT_TRUE(bool(m));
  EXPECT_EQ(m->TriangleCount(), 101u);
  for (const Vec3& p : m->positions) ASSERT_EQ(p.y, 0.f);
  double area = 0;
  for (size_t t = 0; t < m->TriangleCount(); ++t) {
    const Vec3 a = m->positions[m->indices[3 * t]], b = m->positions[m->indices[3 * t + 1]],
               c = m->positions[m->indices[3 * t + 2]];
    area += 0.5 * glm::length(glm::cross(b - a, c - a));
  }
  EXPECT_NEAR(area, 4.0, 1e-5);  // the 2 x 2 square, split and nothing lost
  EXPECT_FALSE(bool(RefineToCount(plane, 1)));
}

TEST(MeshRefine, DisplacementIsDeterministicAndBounded) {
  DisplaceOptions o;
  o.amplitude = 0.05f, o.frequency = 3, o.seed = 7;
  auto a = RefineToCount(Octahedron(), 600), b = RefineToCount(Octahedron(), 600);
  ASSERT_TRUE(bool(a) && bool(b));
  const TriangleMesh before = *a;
  DisplaceAlongNormals(*a, o);
  DisplaceAlongNormals(*b, o);
  ASSERT_EQ(a->positions.size(), b->positions.size());
  EXPECT_EQ(0, std::memcmp(a->positions.data(), b->positions.data(), a->positions.size() * sizeof(Vec3)));
  double moved = 0;
  for (size_t i = 0; i < before.positions.size(); ++i) {
    const double d = glm::length(a->positions[i] - before.positions[i]);
    ASSERT_LE(d, o.amplitude * 1.0001);
    moved = std::max(moved, d);
  }
  EXPECT_GT(moved, 0.3 * o.amplitude);
  // Another seed, another surface.
  o.seed = 8;
  DisplaceAlongNormals(*b, o);
  EXPECT_NE(0, std::memcmp(a->positions.data(), b->positions.data(), a->positions.size() * sizeof(Vec3)));
  for (float x : {-3.7f, 0.f, 0.21f, 5.5f}) {
    const float n = DisplacementNoise(Vec3(x, 0.3f * x, 1.1f), o);
    EXPECT_GE(n, -1.f);
    EXPECT_LE(n, 1.f);
  }
}

// The examples' smallest thesis size, on the real bunny (scripts/fetch-data
// puts it in the build tree; the test skips when it was never fetched).
TEST(MeshRefine, ToolMakesTheHektorSizeFromTheBunny) {
  const std::string bunny = std::string(SHL_BINARY_DIR) + "/data/bunny.obj";
  if (!std::filesystem::exists(bunny)) GTEST_SKIP() << bunny << " not fetched (scripts/fetch-data)";
  const std::string dir = std::filesystem::temp_directory_path() / ("shl-meshrefine-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string tool = std::string(SHL_BINARY_DIR) + "/tools/meshrefine/meshrefine -q ";
  const std::string args = bunny + " --triangles 35890 --displace 0.03 --frequency 2 -o ";
  ASSERT_EQ(std::system((tool + args + dir + "/a.obj").c_str()), 0);
  ASSERT_EQ(std::system((tool + args + dir + "/b.obj").c_str()), 0);
  const auto a = LoadMesh(dir + "/a.obj");
  ASSERT_TRUE(bool(a)) << a.message();
  EXPECT_EQ(a->TriangleCount(), 35890u);
  auto bytes = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes(dir + "/a.obj"), bytes(dir + "/b.obj"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shl
