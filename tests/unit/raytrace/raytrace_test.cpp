#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "raytrace/mesh.h"
#include "raytrace/scene.h"
#include "raytrace/sampleelimination.h"
#include "raytrace/surfacesample.h"
#include "util/parallel.h"

namespace shl {
namespace {

// Fibonacci-sphere directions: nearly uniform and deterministic, so solid
// angle fractions converge like 1/N instead of 1/sqrt(N).
std::vector<Vec3> SphereDirections(int n) {
  std::vector<Vec3> d(n);
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(1.0 - z * z);
    d[i] = Vec3(float(r * std::cos(golden * i)), float(r * std::sin(golden * i)), float(z));
  }
  return d;
}

// Every temporary path this program makes, removed when it exits so that
// repeated runs do not litter TMPDIR.
std::string TempPath(const std::string& name) {
  struct Registry {
    std::vector<std::string> paths;
    ~Registry() {
      for (const auto& p : paths) std::remove(p.c_str());
    }
  };
  static Registry registry;
  registry.paths.push_back(testing::TempDir() + std::to_string(getpid()) + "-" + name);
  return registry.paths.back();
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  std::ofstream(path) << text;
  return path;
}

TEST(Scene, RayHitsTriangleAtKnownDistance) {
  TriangleMesh m;
  m.positions = {{-1, -1, 5}, {1, -1, 5}, {0, 1, 5}};
  m.indices = {0, 1, 2};
  Scene scene;
  auto id = scene.AddMesh(m);
  ASSERT_TRUE(id) << id.message();
  ASSERT_TRUE(scene.Commit().ok());
  Hit h = scene.Intersect(Ray({0, 0, 0}, {0, 0, 1}, 0, 100));
  ASSERT_TRUE(h.Valid());
  EXPECT_NEAR(h.t, 5.0f, 1e-5f);
  EXPECT_EQ(h.geometry, *id);
  EXPECT_EQ(h.primitive, 0u);
  // Oblique ray: distance 5/cos.
  const Vec3 d = glm::normalize(Vec3(0.05f, 0.02f, 1.0f));
  h = scene.Intersect(Ray({0, 0, 0}, d, 0, 100));
  ASSERT_TRUE(h.Valid());
  EXPECT_NEAR(h.t, 5.0f / d.z, 1e-4f);
  // Max distance shorter than the hit: no occlusion; longer: occluded.
  Ray shortRay({0, 0, 0}, {0, 0, 1}, 0, 4.9f);
  EXPECT_FALSE(scene.Occluded(shortRay));
  Ray longRay({0, 0, 0}, {0, 0, 1}, 0, 5.1f);
  EXPECT_TRUE(scene.Occluded(longRay));
  // tnear beyond the triangle skips it.
  Ray pastRay({0, 0, 0}, {0, 0, 1}, 5.1f, 100);
  EXPECT_FALSE(scene.Occluded(pastRay));
  // Missing the triangle.
  EXPECT_FALSE(scene.Intersect(Ray({5, 5, 0}, {0, 0, 1}, 0, 100)).Valid());
  EXPECT_EQ(scene.TriangleCount(), 1u);
  EXPECT_GT(scene.MemoryBytes(), 0);
}

TEST(Scene, RayHitsDiskAtKnownDistanceAndRadius) {
  Scene scene;
  std::vector<Vec3> p = {{0, 0, 3}, {10, 0, 0}};
  std::vector<Vec3> n = {{0, 0, -2}, {1, 0, 0}};  // normals need not be unit
  std::vector<float> r = {0.5f, 1.0f};
  auto id = scene.AddDisks(p, n, r);
  ASSERT_TRUE(id) << id.message();
  ASSERT_TRUE(scene.Commit().ok());
  Hit h = scene.Intersect(Ray({0.3f, 0.3f, 0}, {0, 0, 1}, 0, 100));
  ASSERT_TRUE(h.Valid());
  EXPECT_NEAR(h.t, 3.0f, 1e-5f);
  EXPECT_EQ(h.primitive, 0u);
  // Just inside / outside the radius (0.5).
  EXPECT_TRUE(scene.Intersect(Ray({0.49f, 0, 0}, {0, 0, 1}, 0, 100)).Valid());
  EXPECT_FALSE(scene.Intersect(Ray({0.51f, 0, 0}, {0, 0, 1}, 0, 100)).Valid());
  // Disks are two-sided: from behind too.
  h = scene.Intersect(Ray({0, 0, 6}, {0, 0, -1}, 0, 100));
  ASSERT_TRUE(h.Valid());
  EXPECT_NEAR(h.t, 3.0f, 1e-5f);
  h = scene.Intersect(Ray({0, 0.5f, 0}, {1, 0, 0}, 0, 100));
  ASSERT_TRUE(h.Valid());
  EXPECT_EQ(h.primitive, 1u);
  EXPECT_NEAR(h.t, 10.0f, 1e-4f);
  EXPECT_EQ(scene.DiskCount(), 2u);
}

TEST(Scene, HalfSpaceBlocksHalfOfUniformDirections) {
  // A plane far larger than the distance to it: the blocked solid angle is
  // 2pi minus the sliver beyond the plane's edges.
  Scene scene;
  ASSERT_TRUE(scene.AddMesh(GroundPlane({0, 0, 0}, 1e5f)));
  ASSERT_TRUE(scene.Commit().ok());
  const std::vector<Vec3> dirs = SphereDirections(20000);
  std::vector<Ray> rays;
  for (const Vec3& d : dirs) rays.emplace_back(Vec3(0, 1e-2f, 0), d, 0.0f, 1e30f);
  scene.Occluded(std::span<Ray>(rays));
  int blocked = 0;
  for (const Ray& r : rays) blocked += r.Blocked();
  EXPECT_NEAR(double(blocked) / double(rays.size()), 0.5, 1e-3);
}

TEST(Scene, DiskOfKnownAngularSize) {
  // A disk of radius R at distance d subtends the cap 1 - cos(alpha) with
  // cos(alpha) = d / sqrt(d^2 + R^2): fraction (1 - cos alpha) / 2.
  for (float radius : {0.5f, 1.0f, 3.0f}) {
    const float dist = 2.0f;
    Scene scene;
    std::vector<Vec3> p = {{0, 0, dist}}, n = {{0, 0, 1}};
    std::vector<float> r = {radius};
    ASSERT_TRUE(scene.AddDisks(p, n, r));
    ASSERT_TRUE(scene.Commit().ok());
    const std::vector<Vec3> dirs = SphereDirections(40000);
    std::vector<Ray> rays;
    for (const Vec3& d : dirs) rays.emplace_back(Vec3(0), d, 0.0f, 1e30f);
    scene.Occluded(std::span<Ray>(rays));
    int blocked = 0;
    for (const Ray& ray : rays) blocked += ray.Blocked();
    const double expected = 0.5 * (1.0 - dist / std::sqrt(dist * dist + radius * radius));
    EXPECT_NEAR(double(blocked) / double(rays.size()), expected, 2e-3) << "radius " << radius;
  }
}

TEST(Scene, OwnDiskNeverOccludesItsPointsRays) {
  // A point's rays start at its disk's centre; with tnear = bias the disk
  // (and coplanar neighbours) never block them, in any direction. Another
  // point above the disks is blocked below.
  Scene scene;
  std::vector<Vec3> p = {{0, 0, 0}, {0.3f, 0.1f, 0}}, n = {{0, 0, 1}, {0, 0, 1}};
  std::vector<float> r = {1.0f, 1.0f};
  ASSERT_TRUE(scene.AddDisks(p, n, r));
  ASSERT_TRUE(scene.Commit().ok());
  const std::vector<Vec3> dirs = SphereDirections(4096);
  std::vector<Ray> rays;
  for (const Vec3& d : dirs) rays.emplace_back(p[0], d, 1e-4f, 1e30f);
  scene.Occluded(std::span<Ray>(rays));
  for (const Ray& ray : rays) ASSERT_FALSE(ray.Blocked()) << ray.dirX << " " << ray.dirY << " " << ray.dirZ;
  Ray down(Vec3(0, 0, 0.5f), Vec3(0, 0, -1), 1e-4f, 1e30f);
  EXPECT_TRUE(scene.Occluded(down));
}

TEST(Scene, StreamPacketAndSingleQueriesAgree) {
  // Random disks and triangles; every query path must give the same answer.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Vec3> p, n;
  std::vector<float> r;
  for (int i = 0; i < 500; ++i) {
    p.emplace_back(u(rng), u(rng), u(rng));
    n.emplace_back(u(rng), u(rng), u(rng) + 2.0f);
    r.push_back(0.02f + 0.05f * (u(rng) + 1));
  }
  TriangleMesh m;
  for (int t = 0; t < 200; ++t) {
    const Vec3 c(u(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k) {
      m.positions.push_back(c + 0.1f * Vec3(u(rng), u(rng), u(rng)));
      m.indices.push_back(uint32_t(m.positions.size() - 1));
    }
  }
  Scene scene;
  ASSERT_TRUE(scene.AddDisks(p, n, r));
  ASSERT_TRUE(scene.AddMesh(m));
  ASSERT_TRUE(scene.Commit().ok());
  std::vector<Ray> rays;
  for (int i = 0; i < 3001; ++i) {
    const Vec3 d = glm::normalize(Vec3(u(rng), u(rng), u(rng)) + Vec3(1e-3f));
    rays.emplace_back(Vec3(u(rng), u(rng), u(rng)), d, 1e-3f, 0.2f + 2.0f * (u(rng) + 1));
  }
  std::vector<Ray> stream = rays, packets = rays;
  scene.Occluded(std::span<Ray>(stream));
  scene.OccludedPackets(std::span<Ray>(packets));
  // Closest hits as a stream (more rays than one of its chunks).
  std::vector<Hit> streamHits(rays.size());
  scene.Intersect(rays, streamHits);
  int blocked = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    Ray single = rays[i];
    const bool s = scene.Occluded(single);
    // Brute force through the closest hit: blocked iff a hit lies in range.
    const Hit h = scene.Intersect(rays[i]);
    ASSERT_EQ(streamHits[i].geometry, h.geometry) << i;
    ASSERT_EQ(streamHits[i].primitive, h.primitive) << i;
    ASSERT_EQ(streamHits[i].t, h.t) << i;
    const bool brute = h.Valid() && h.t <= rays[i].tfar;
    ASSERT_EQ(stream[i].Blocked(), s) << i;
    ASSERT_EQ(packets[i].Blocked(), s) << i;
    ASSERT_EQ(brute, s) << i;
    blocked += s;
  }
  // The configuration must exercise both outcomes.
  EXPECT_GT(blocked, 100);
  EXPECT_LT(blocked, int(rays.size()) - 100);
}

// Brute force for disk occluders: the exact rule of raytrace/scene.h in
// double precision. Returns -1 when the ray grazes some disk (rim, plane or
// a range end within a tolerance), where float results may differ.
int BruteForceDiskOcclusion(const Ray& ray, const std::vector<Vec3>& p, const std::vector<Vec3>& n,
                            const std::vector<float>& r, float scale, double* closest = nullptr,
                            size_t* closestDisk = nullptr) {
  const DVec3 o(ray.Origin()), d(ray.Direction());
  bool blocked = false;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < p.size(); ++i) {
    const DVec3 nn = glm::normalize(DVec3(n[i])), c(p[i]);
    const double radius = double(r[i]) * scale;
    const double cosine = glm::dot(d, nn);
    const double height = glm::dot(c - o, nn);
    if (std::abs(height) < 1e-9) continue;  // the ray starts in the disk's plane: t = 0
    if (std::abs(cosine) < 1e-3) {
      if (std::abs(height) < 2 * radius) return -1;
      continue;
    }
    const double t = height / cosine;
    const double dist = glm::length(o + t * d - c);
    const double tol = 1e-4 * (1 + t);
    if (std::abs(dist - radius) < 1e-4 * radius + tol) return -1;
    if (std::abs(t - ray.tnear) < tol || std::abs(t - ray.tfar) < tol) return -1;
    if (t >= ray.tnear && t <= ray.tfar && dist <= radius) {
      blocked = true;
      if (t < best) {
        best = t;
        if (closestDisk) *closestDisk = i;
      }
    }
  }
  if (closest) *closest = best;
  return blocked ? 1 : 0;
}

TEST(Scene, DiskOccludersAgreeWithBruteForce) {
  // A small cloud of overlapping disks on a bumpy sheet plus random ones;
  // rays from the disks' centres (as the bake casts them, tnear = radius)
  // and from random points. Every query path of both disk primitives must
  // give exactly the brute-force answer for rays that do not graze a rim.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Vec3> p, n;
  std::vector<float> r;
  for (int i = 0; i < 400; ++i) {
    const float x = u(rng), y = u(rng);
    p.emplace_back(x, y, 0.2f * std::sin(3 * x) * std::cos(2 * y));
    n.emplace_back(-0.6f * std::cos(3 * x) * std::cos(2 * y) + 0.1f * u(rng), 0.4f * std::sin(3 * x) * std::sin(2 * y), 1);
    r.push_back(0.06f + 0.03f * (u(rng) + 1));
  }
  for (int i = 0; i < 100; ++i) {
    p.emplace_back(u(rng), u(rng), 0.5f + 0.5f * u(rng));
    n.emplace_back(u(rng), u(rng), u(rng) + 1e-3f);
    r.push_back(0.05f + 0.05f * (u(rng) + 1));
  }
  std::vector<Ray> rays;
  for (size_t i = 0; i < p.size(); i += 3)
    for (int k = 0; k < 12; ++k) {
      const Vec3 d = glm::normalize(Vec3(u(rng), u(rng), u(rng)) + Vec3(1e-4f));
      rays.emplace_back(p[i], d, r[i], 0.3f + 3 * (u(rng) + 1));
    }
  for (int i = 0; i < 3000; ++i) {
    const Vec3 d = glm::normalize(Vec3(u(rng), u(rng), u(rng)) + Vec3(1e-4f));
    rays.emplace_back(Vec3(u(rng), u(rng), u(rng)), d, 1e-3f, 0.2f + 2 * (u(rng) + 1));
  }
  for (DiskPrimitive primitive : {DiskPrimitive::Quad, DiskPrimitive::EmbreeDisc})
    for (float scale : {1.0f, 0.5f}) {
      SCOPED_TRACE(testing::Message() << (primitive == DiskPrimitive::Quad ? "quads" : "Embree discs")
                                      << ", radius scale " << scale);
      Scene scene;
      DiskOptions options;
      options.primitive = primitive;
      options.radiusScale = scale;
      ASSERT_TRUE(scene.AddDisks(p, n, r, "disks", options));
      ASSERT_TRUE(scene.Commit().ok());
      std::vector<Ray> stream = rays, packets = rays;
      scene.Occluded(std::span<Ray>(stream));
      scene.OccludedPackets(std::span<Ray>(packets));
      int compared = 0, blocked = 0;
      for (size_t i = 0; i < rays.size(); ++i) {
        double closest = 0;
        size_t disk = 0;
        const int brute = BruteForceDiskOcclusion(rays[i], p, n, r, scale, &closest, &disk);
        if (brute < 0) continue;
        ++compared;
        blocked += brute;
        Ray single = rays[i];
        ASSERT_EQ(scene.Occluded(single), brute == 1) << "ray " << i;
        ASSERT_EQ(stream[i].Blocked(), brute == 1) << "ray " << i;
        ASSERT_EQ(packets[i].Blocked(), brute == 1) << "ray " << i;
        const Hit h = scene.Intersect(rays[i]);
        if (brute == 1) {
          ASSERT_TRUE(h.Valid()) << "ray " << i;
          EXPECT_EQ(h.primitive, disk) << "ray " << i;
          EXPECT_NEAR(h.t, closest, 1e-4 * (1 + closest)) << "ray " << i;
        } else if (h.Valid()) {
          EXPECT_GT(h.t, rays[i].tfar) << "ray " << i;
        }
      }
      EXPECT_GT(compared, int(rays.size()) * 8 / 10);
      EXPECT_GT(blocked, compared / 10);
      EXPECT_LT(blocked, compared * 9 / 10);
    }
}

TEST(Scene, RejectsBadDisksAndMeshes) {
  Scene scene;
  std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}}, n = {{0, 0, 1}, {0, 0, 0}};
  std::vector<float> r = {1, 1};
  auto a = scene.AddDisks(p, n, r, "cloud.ptc");
  ASSERT_FALSE(a);
  EXPECT_EQ(a.message(), "cloud.ptc: point 1: normal is zero (disks need an orientation)");
  n[1] = {0, 0, 1};
  p[0].x = std::nanf("");
  a = scene.AddDisks(p, n, r, "cloud.ptc");
  ASSERT_FALSE(a);
  EXPECT_EQ(a.message(), "cloud.ptc: point 0: position is not finite");
  p[0].x = 0;
  r[1] = 0;
  EXPECT_FALSE(scene.AddDisks(p, n, r, "cloud.ptc"));
  r[1] = 1;
  DiskOptions bad;
  bad.radiusScale = 0;
  a = scene.AddDisks(p, n, r, "cloud.ptc", bad);
  ASSERT_FALSE(a);
  EXPECT_EQ(a.message(), "cloud.ptc: occluder radius scale 0.000000 is not positive and finite");
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}};
  m.indices = {0, 1, 2};
  auto b = scene.AddMesh(m, "m.obj");
  ASSERT_FALSE(b);
  EXPECT_EQ(b.message(), "m.obj: triangle 1 refers to vertex 3 of 2");
}

TEST(Mesh, LoadsObjWithAndWithoutNormals) {
  const std::string path = WriteTemp("quad.obj",
                                     "# a unit quad in z=0\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  auto mesh = LoadMesh(path);
  ASSERT_TRUE(mesh) << mesh.message();
  EXPECT_EQ(mesh->TriangleCount(), 2u);
  ASSERT_EQ(mesh->normals.size(), 4u);
  for (const Vec3& n : mesh->normals) EXPECT_NEAR(n.z, 1.0f, 1e-6f);
  EXPECT_NEAR(SurfaceArea(*mesh), 1.0, 1e-6);
  // Round trip through WriteObj, with normals.
  const std::string out = TempPath("quad_out.obj");
  ASSERT_TRUE(WriteObj(*mesh, out).ok());
  auto again = LoadMesh(out);
  ASSERT_TRUE(again) << again.message();
  EXPECT_EQ(again->positions, mesh->positions);
  EXPECT_EQ(again->indices, mesh->indices);
  EXPECT_EQ(again->normals, mesh->normals);
}

TEST(Mesh, BadFilesGiveOneLineErrors) {
  auto missing = LoadMesh("/nonexistent/bunny.obj");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("/nonexistent/bunny.obj: cannot open"), std::string::npos);
  const std::string range = WriteTemp("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  auto r = LoadMesh(range);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.message().find('\n'), std::string::npos);
  EXPECT_NE(r.message().find(range), std::string::npos);
  const std::string empty = WriteTemp("empty.obj", "# nothing\n");
  auto e = LoadMesh(empty);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.message(), empty + ": no triangles");
  const std::string nan = WriteTemp("nan.obj", "v 0 0 0\nv 1e400 0 0\nv 0 1 0\nf 1 2 3\n");
  auto n = LoadMesh(nan);
  ASSERT_FALSE(n);
  EXPECT_EQ(n.message(), nan + ":2: vertex coordinate 1e400 is beyond the float range");
  const std::string badPly = WriteTemp("a.ply", "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n");
  auto ply = LoadMesh(badPly);
  ASSERT_FALSE(ply);
  EXPECT_EQ(ply.message().find('\n'), std::string::npos);
  EXPECT_EQ(ply.message().rfind(badPly, 0), 0u) << ply.message();
}

// tinyobjloader reads "nan", "inf" and "abc" as 0 and 1e39 as inf: a bad
// vertex would move to the origin or its triangle drop out.
TEST(Mesh, ObjNumbersAreCheckedWithTheLine) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  auto error = [](const std::string& text) {
    auto m = ParseMesh(text, MeshFormat::Obj, "m.obj");
    return m ? std::string("parsed") : m.message();
  };
  EXPECT_EQ(error("v nan 0 0\n" + tri), "m.obj:1: vertex is not finite");
  EXPECT_EQ(error("# a comment\nv 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n"), "m.obj:3: vertex is not finite");
  EXPECT_EQ(error("v 0 -infinity 0\n" + tri), "m.obj:1: vertex is not finite");
  EXPECT_EQ(error("v 0 0 1e39\n" + tri), "m.obj:1: vertex coordinate 1e39 is beyond the float range");
  EXPECT_EQ(error("v 0 abc 0\n" + tri), "m.obj:1: 'abc' is not a number");
  EXPECT_EQ(error("v 0 1\n" + tri), "m.obj:1: vertex needs 3 coordinates");
  EXPECT_EQ(error(tri + "vn nan 0 1\n"), "m.obj:5: normal is not finite");
  EXPECT_EQ(error(tri + "vt 0.5 -inf\n"), "m.obj:5: texture coordinate is not finite");
  EXPECT_EQ(error(tri + "vt\n"), "m.obj:5: texture coordinate needs 1 coordinate");
  // Line numbers count \r\n and a lone \r as one line end each.
  EXPECT_EQ(error("v 0 0 0\r\nv 1 0 0\rv 0 nan 0\r\nf 1 2 3\r\n"), "m.obj:3: vertex is not finite");
  // What OBJ writers put on vertex lines still parses: '+', exponents, a w
  // or vertex colours, trailing comments, tabs.
  auto ok = ParseMesh("v\t+0 0 0 1\nv 1.5e0 -0 .0 # right\nv 0 1 0 0.2 0.3 0.4\nvt 1\nf 1 2 3\n", MeshFormat::Obj,
                      "ok.obj");
  ASSERT_TRUE(ok) << ok.message();
  EXPECT_EQ(ok->positions[1], Vec3(1.5f, 0, 0));
  // PLY normals that are not finite are an error too, not silently replaced.
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  auto ply = ParseMesh(header + "0 0 0 0 0 1\n1 0 0 0 nan 1\n0 1 0 0 0 1\n3 0 1 2\n", MeshFormat::Ply, "n.ply");
  ASSERT_FALSE(ply);
  EXPECT_EQ(ply.message(), "n.ply: vertex 2: normal is not finite");
}

TEST(Mesh, ParsesFromMemoryAndRejectsBadContentWithTheName) {
  auto tri = ParseMesh("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", MeshFormat::Obj, "mem.obj");
  ASSERT_TRUE(tri) << tri.message();
  EXPECT_EQ(tri->TriangleCount(), 1u);
  ASSERT_EQ(tri->normals.size(), 3u);
  EXPECT_EQ(tri->normals[0], Vec3(0, 0, 1));
  auto notPly = ParseMesh("v 0 0 0\n", MeshFormat::Ply, "x.ply");
  ASSERT_FALSE(notPly);
  EXPECT_EQ(notPly.message(), "x.ply: not a PLY file (no 'ply' magic line)");
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  auto range = ParseMesh(header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", MeshFormat::Ply, "r.ply");
  ASSERT_FALSE(range);
  EXPECT_EQ(range.message().rfind("r.ply: ", 0), 0u) << range.message();
  EXPECT_EQ(range.message().find('\n'), std::string::npos);
  auto nan = ParseMesh(header + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", MeshFormat::Ply, "n.ply");
  ASSERT_FALSE(nan);
  EXPECT_EQ(nan.message().rfind("n.ply: ", 0), 0u) << nan.message();
  // Binary bodies: a truncated face list and an index past the vertices
  // are caught before Assimp sees them, with the byte offset.
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const size_t body = bin.size();
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  bin.append(reinterpret_cast<const char*>(v), sizeof v);
  const unsigned char count = 3;
  const int32_t idx[3] = {0, 1, 5};
  bin.append(reinterpret_cast<const char*>(&count), 1);
  bin.append(reinterpret_cast<const char*>(idx), sizeof idx);
  auto badIndex = ParseMesh(bin, MeshFormat::Ply, "b.ply");
  ASSERT_FALSE(badIndex);
  EXPECT_EQ(badIndex.message(), "b.ply: byte " + std::to_string(body + 45) +
                                    ": element 'face' item 0: vertex index 5 is out of range (3 vertices)");
  auto cut = ParseMesh(std::string_view(bin).substr(0, bin.size() - 2), MeshFormat::Ply, "c.ply");
  ASSERT_FALSE(cut);
  EXPECT_EQ(cut.message(), "c.ply: byte " + std::to_string(body + 37) + ": element 'face' item 0: file ends early");
  auto liar = ParseMesh("ply\nformat ascii 1.0\nelement vertex 99999999999\nend_header\n", MeshFormat::Ply, "l.ply");
  ASSERT_FALSE(liar);
  EXPECT_EQ(liar.message(), "l.ply: line 3: element 'vertex' claims more items than the file has bytes");
  auto empty = ParseMesh("", MeshFormat::Obj, "e.obj");
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.message(), "e.obj: no triangles");
}

// Assimp reads an ASCII PLY body one item a line and crashes or misreads
// other layouts, and stops a header line at a NUL: such files are refused
// before it sees them, with the item or line (found by fuzz_mesh).
TEST(Mesh, PlyLayoutsAssimpMisreadsAreRefused) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string quad = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
  ASSERT_TRUE(ParseMesh(header + quad + "\n\n", MeshFormat::Ply, "q.ply"));  // trailing blank lines are fine
  struct Case {
    std::string text, message;
  };
  const Case cases[] = {
      {header + "\n" + quad, "q.ply: element 'vertex' item 0: an empty line comes before it"},
      {header + "0 0 0\n1 0 0\n\n1 1 0\n0 1 0\n4 0 1 2 3\n", "q.ply: element 'vertex' item 2: an empty line comes before it"},
      {header + "0 0 0\n1 0\n0\n1 1 0\n0 1 0\n4 0 1 2 3\n", "q.ply: element 'vertex' item 1: is split over lines (one item a line)"},
      {header + "0 0 0 1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n", "q.ply: element 'vertex' item 1: does not start a line (one item a line)"},
      {header + quad + "junk\n", "q.ply: token 18 ('junk') follows the last element"},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 0\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n",
       "q.ply: no triangles (the face element is empty)"},
      {std::string("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float \0z\n", 90) +
           "element face 1\nproperty list uchar int vertex_indices\nend_header\n" + quad,
       "q.ply: line 6: control byte \\x00 in the header"},
  };
  for (const Case& c : cases) {
    auto m = ParseMesh(c.text, MeshFormat::Ply, "q.ply");
    ASSERT_FALSE(m) << c.message;
    EXPECT_EQ(m.message(), c.message);
  }
}

TEST(Mesh, LoadsAsciiPlyQuad) {
  const std::string path = WriteTemp("quad.ply",
                                     "ply\nformat ascii 1.0\nelement vertex 4\n"
                                     "property float x\nproperty float y\nproperty float z\n"
                                     "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                     "0 0 0\n2 0 0\n2 1 0\n0 1 0\n4 0 1 2 3\n");
  auto mesh = LoadMesh(path);
  ASSERT_TRUE(mesh) << mesh.message();
  EXPECT_EQ(mesh->TriangleCount(), 2u);
  EXPECT_NEAR(SurfaceArea(*mesh), 2.0, 1e-6);
  ASSERT_EQ(mesh->normals.size(), mesh->positions.size());
  for (const Vec3& n : mesh->normals) EXPECT_NEAR(n.z, 1.0f, 1e-6f);  // counter-clockwise: +z
}

TEST(Mesh, LoadsBinaryPlyWithNormals) {
  // A binary little-endian PLY written byte by byte: one triangle in the
  // y = 0 plane whose file normals point along -y (not what its winding says).
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
      "property float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  auto putFloat = [&](float f) { bytes.append(reinterpret_cast<const char*>(&f), 4); };
  const float verts[3][3] = {{0, 0, 0}, {0, 0, 3}, {3, 0, 0}};
  for (const auto& v : verts) {
    for (float c : v) putFloat(c);
    putFloat(0), putFloat(-1), putFloat(0);
  }
  bytes.push_back(char(3));
  for (int32_t i : {0, 1, 2}) bytes.append(reinterpret_cast<const char*>(&i), 4);
  auto mesh = LoadMesh(WriteTemp("tri.ply", bytes));
  ASSERT_TRUE(mesh) << mesh.message();
  ASSERT_EQ(mesh->TriangleCount(), 1u);
  EXPECT_NEAR(SurfaceArea(*mesh), 4.5, 1e-6);
  ASSERT_EQ(mesh->normals.size(), 3u);
  for (const Vec3& n : mesh->normals) EXPECT_NEAR(n.y, -1.0f, 1e-6f);
}

TEST(Mesh, SubdivisionQuadruplesTrianglesAndKeepsArea) {
  TriangleMesh m = GroundPlane({0, 0, 0}, 1.0f);
  TriangleMesh s = Subdivide(m, 3);
  EXPECT_EQ(s.TriangleCount(), 2u * 64u);
  // (2^3 + 1)^2 grid vertices: shared edges get one vertex.
  EXPECT_EQ(s.positions.size(), 81u);
  EXPECT_NEAR(SurfaceArea(s), 4.0, 1e-5);
  ASSERT_TRUE(s.Validate("s").ok());
  ASSERT_EQ(s.normals.size(), s.positions.size());
}

TEST(SurfaceSample, OnSurfaceInProportionToAreaAndMortonSorted) {
  // Two triangles of areas 1 and 3 on parallel planes: counts about 1:3
  // (exactly 1:3 when placed independently), points on their plane.
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {2, 0, 0}, {0, 1, 0}, {0, 0, 1}, {2, 0, 1}, {0, 3, 1}};
  m.indices = {0, 1, 2, 3, 4, 5};
  ComputeVertexNormals(m);
  for (SurfacePlacement placement : {SurfacePlacement::kBlueNoise, SurfacePlacement::kIndependent}) {
    auto samples = SampleSurface(m, 4000, 1, 1.5f, placement);
    ASSERT_TRUE(samples) << samples.message();
    ASSERT_EQ(samples->size(), 4000u);
    int onFirst = 0;
    for (const SurfaceSample& s : *samples) {
      if (s.triangle == 0) {
        ++onFirst;
        EXPECT_NEAR(s.position.z, 0.0f, 1e-6f);
        EXPECT_LE(s.position.x / 2 + s.position.y, 1.0f + 1e-5f);
      } else {
        EXPECT_NEAR(s.position.z, 1.0f, 1e-6f);
      }
      EXPECT_NEAR(glm::length(s.normal), 1.0f, 1e-5f);
      EXPECT_NEAR(s.normal.z, 1.0f, 1e-5f);
    }
    if (placement == SurfacePlacement::kIndependent) EXPECT_EQ(onFirst, 1000);
    else EXPECT_NEAR(onFirst, 1000, 40);  // boundary points, with fewer neighbours, stay a little more often
    EXPECT_NEAR((*samples)[0].radius, 1.5 * std::sqrt(4.0 / (kPi * 4000)), 1e-6);
    MortonSort(*samples);
    Vec3 lo(1e30f), hi(-1e30f);
    for (const auto& s : *samples) lo = glm::min(lo, s.position), hi = glm::max(hi, s.position);
    for (size_t i = 1; i < samples->size(); ++i)
      ASSERT_LE(MortonCode((*samples)[i - 1].position, lo, hi), MortonCode((*samples)[i].position, lo, hi));
  }
}

// The scene of the tool tests: a 4 x 4 ground and a 4 x 2 wall standing
// across it, split into triangles of unequal sizes.
TriangleMesh GroundAndWall() {
  TriangleMesh m;
  m.positions = {{-2, 0, -2}, {2, 0, -2}, {2, 0, 2}, {-2, 0, 2}, {-2, 0, 0}, {2, 0, 0}, {2, 2, 0}, {-2, 2, 0}};
  m.indices = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7};
  ComputeVertexNormals(m);
  return Subdivide(m, 2);
}

// The fraction of the surface outside every sample's disk: independent
// area-uniform probes, each covered when a short ray through it along the
// surface normal meets a disk (what a renderer of the disks sees).
double UncoveredFraction(const TriangleMesh& mesh, const std::vector<SurfaceSample>& samples) {
  std::vector<Vec3> p, n;
  std::vector<float> r;
  for (const SurfaceSample& s : samples) p.push_back(s.position), n.push_back(s.normal), r.push_back(s.radius);
  Scene scene;
  EXPECT_TRUE(scene.AddDisks(p, n, r));
  EXPECT_TRUE(scene.Commit().ok());
  auto probes = SampleSurface(mesh, 100000, 99, 1.0f, SurfacePlacement::kIndependent);
  EXPECT_TRUE(probes);
  const float eps = 0.05f * samples[0].radius;
  size_t uncovered = 0;
  for (const SurfaceSample& q : *probes) {
    Ray ray(q.position + eps * q.normal, -q.normal, 0.0f, 2 * eps);
    uncovered += !scene.Occluded(ray);
  }
  return double(uncovered) / double(probes->size());
}

TEST(SurfaceSample, BlueNoiseDisksCoverTheSurface) {
  // Disks of the default radius (1.5x the spacing radius) leave exp(-2.25) =
  // 10.5% of the surface uncovered when points are placed independently;
  // blue-noise points leave about 0.3% (holes between eliminated samples a
  // little wider than the disks).
  const TriangleMesh mesh = GroundAndWall();
  auto blue = SampleSurface(mesh, 20000, 1);
  auto independent = SampleSurface(mesh, 20000, 1, 1.5f, SurfacePlacement::kIndependent);
  ASSERT_TRUE(blue && independent);
  const double before = UncoveredFraction(mesh, *independent), after = UncoveredFraction(mesh, *blue);
  RecordProperty("uncovered_independent", std::to_string(before));
  RecordProperty("uncovered_blue_noise", std::to_string(after));
  EXPECT_NEAR(before, std::exp(-2.25), 0.01);
  EXPECT_LT(after, 0.005);
}

TEST(SurfaceSample, BlueNoiseKeepsPointsApart) {
  // Nearest-neighbour distances: independent points come arbitrarily close;
  // eliminated ones keep a floor (Poisson-disk property) relative to the
  // hexagonal packing distance 2 rMax of the same count on the same area.
  // Only points facing alike count: ground and wall do not thin each other.
  const TriangleMesh mesh = GroundAndWall();
  const uint64_t n = 5000;
  const double twoRMax = 2 * std::sqrt(SurfaceArea(mesh) / (2 * std::sqrt(3.0) * double(n)));
  for (SurfacePlacement placement : {SurfacePlacement::kBlueNoise, SurfacePlacement::kIndependent}) {
    auto samples = SampleSurface(mesh, n, 3, 1.5f, placement);
    ASSERT_TRUE(samples);
    double nearest = 1e30;
    for (size_t i = 0; i < samples->size(); ++i)
      for (size_t j = i + 1; j < samples->size(); ++j)
        if (glm::dot((*samples)[i].normal, (*samples)[j].normal) > 0.5f)
          nearest = std::min(nearest, double(glm::distance((*samples)[i].position, (*samples)[j].position)));
    if (placement == SurfacePlacement::kBlueNoise) EXPECT_GT(nearest, 0.5 * twoRMax);
    else EXPECT_LT(nearest, 0.1 * twoRMax);
  }
}

TEST(SurfaceSample, DeterministicAndIndependentOfThreads) {
  const TriangleMesh mesh = GroundAndWall();
  std::vector<SurfaceSample> one, two;
  {
    ThreadLimit limit(1);
    one = *SampleSurface(mesh, 3000, 7);
  }
  {
    ThreadLimit limit(2);
    two = *SampleSurface(mesh, 3000, 7);
  }
  ASSERT_EQ(one.size(), two.size());
  for (size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(one[i].position, two[i].position) << i;
    ASSERT_EQ(one[i].normal, two[i].normal) << i;
    ASSERT_EQ(one[i].triangle, two[i].triangle) << i;
  }
  EXPECT_NE((*SampleSurface(mesh, 3000, 8))[0].position, one[0].position);
}

TEST(SurfaceSample, MemoryEstimateCoversCandidatesAndSort) {
  // 5 candidates of 64 bytes per point, more than the sort's 80.
  EXPECT_EQ(SampleSurfaceBytes(1000), 1000u * kCandidatesPerPoint * kEliminationBytesPerCandidate);
  EXPECT_EQ(SampleSurfaceBytes(1000, SurfacePlacement::kIndependent), 1000u * 80);
  EXPECT_FALSE(SampleSurface(GroundAndWall(), 2000000000, 1));  // more candidates than 32-bit indices
}

}  // namespace
}  // namespace shl
