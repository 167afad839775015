// Point-based occlusion and colour bleeding (pointbased/): disk clouds
// against closed forms (a parallel disk's form factor, a wall of height h),
// against an independent brute-force ray cast through the same disks, the
// clusters against drawing every disk, and the cloud files.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <random>

#include <gtest/gtest.h>

#include "pointbased/pointbased.h"
#include "ptc/ptcfile.h"

namespace shl::pointbased {
namespace {

// Disks of side h on a square lattice filling the disk of radius r in the
// plane z = height, facing `normal`.
std::vector<Surfel> DiskCloud(float r, float height, const Vec3& normal, float h, const Vec3& radiosity = Vec3(0)) {
  std::vector<Surfel> s;
  const int k = int(std::ceil(r / h));
  for (int j = -k; j < k; ++j)
    for (int i = -k; i < k; ++i) {
      const float x = (float(i) + 0.5f) * h, y = (float(j) + 0.5f) * h;
      if (x * x + y * y <= r * r) s.push_back({Vec3(x, y, height), normal, h * h, radiosity});
    }
  return s;
}

PointBasedResult ShadeOne(const SurfelTree& tree, const Vec3& P, const Vec3& N, PointBasedOptions o = {}) {
  PointBasedShader shader(o);
  return shader.Shade(tree, P, N);
}

TEST(PointBased, ACircleAnywhereOnTheCubeCoversItsProjectedSolidAngle) {
  // One circle of angular radius rho around the normal: the cosine-weighted
  // covered fraction of the hemisphere is sin^2 rho. Wherever the circle
  // falls on the cube's faces (their centres, edges and corners, where
  // each face's pixel range of the circle is bounded separately) it covers
  // about what it covers at a face's centre, and that is about sin^2 rho
  // (the raster treats circles as flat, a few percent off at 0.6 radians).
  CubeRaster raster(12);
  auto covered = [&](const Vec3& dir, float rho) {
    const Vec3 d = glm::normalize(dir);
    raster.Clear();
    raster.AddDisk(d, rho, Vec3(1), 1, 0.1f);
    const CubeRaster::Coverage c = raster.Integrate(d, kPiF / 2, Vec3(0));
    EXPECT_NEAR(c.colour.x, c.occlusion, 1e-5);
    return c.occlusion;
  };
  std::mt19937 rng(7);
  std::normal_distribution<float> gauss;
  std::vector<Vec3> dirs = {Vec3(1, 1, 0), Vec3(1, 1, 1), Vec3(-1, 1, -1), Vec3(1, 0.02f, -0.99f)};
  for (int k = 0; k < 300; ++k) dirs.push_back(Vec3(gauss(rng), gauss(rng), gauss(rng)));
  // Tolerances: the spread over the places a circle can fall (a circle of
  // pixel size shares itself among a varying number of pixels).
  for (const auto [rho, spread] : {std::pair{0.15f, 0.12f}, std::pair{0.3f, 0.02f}, std::pair{0.6f, 0.02f}}) {
    const float expected = std::sin(rho) * std::sin(rho), centre = covered(Vec3(0, 0, 1), rho);
    EXPECT_NEAR(centre, expected, 0.08 * expected) << rho;
    double worst = 0;
    for (const Vec3& dir : dirs) {
      const float c = covered(dir, rho);
      worst = std::max(worst, double(std::abs(c - centre) / centre));
      EXPECT_NEAR(c, centre, spread * centre) << rho << " at " << dir.x << " " << dir.y << " " << dir.z;
    }
    std::printf("circle of %.2f rad: %.4f at a face's centre (sin^2 rho %.4f), elsewhere within %.4f of it\n", rho,
                centre, expected, worst);
  }
}

TEST(PointBased, AParallelDiskOccludesItsFormFactorAndBleedsItsColour) {
  for (float d : {0.5f, 1.0f, 2.0f}) {
    const Vec3 colour(1, 0.5f, 0.25f);
    const SurfelTree tree = SurfelTree::Build(DiskCloud(1, d, Vec3(0, 0, -1), 0.02f, colour));
    const PointBasedResult r = ShadeOne(tree, Vec3(0), Vec3(0, 0, 1));
    const float formFactor = 1 / (1 + d * d);  // r^2 / (r^2 + d^2)
    EXPECT_NEAR(r.occlusion, formFactor, 0.02) << "d = " << d;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.indirect[c], colour[c] * formFactor, 0.02) << "d = " << d;
  }
}

TEST(PointBased, HitsidesCountsOnlyTheNamedSideOfTheDisks) {
  // The disks face up, away from the point below them.
  const SurfelTree tree = SurfelTree::Build(DiskCloud(1, 1, Vec3(0, 0, 1), 0.02f, Vec3(1)));
  PointBasedOptions o;
  o.sides = Sides::Front;
  EXPECT_NEAR(ShadeOne(tree, Vec3(0), Vec3(0, 0, 1), o).occlusion, 0, 1e-6);
  o.sides = Sides::Back;
  const PointBasedResult back = ShadeOne(tree, Vec3(0), Vec3(0, 0, 1), o);
  EXPECT_NEAR(back.occlusion, 0.5, 0.02);
  EXPECT_NEAR(back.indirect.x, 0, 1e-6);  // the back of a disk gives no light
  o.sides = Sides::Both;
  EXPECT_NEAR(ShadeOne(tree, Vec3(0), Vec3(0, 0, 1), o).occlusion, 0.5, 0.02);
}

// The cosine-weighted fraction of the hemisphere over +z at the origin that
// hits the rectangle x = d, |y| <= halfWidth, 0 <= z <= height: a midpoint
// rule over 1024 x 1024 cells of the cosine-weighted square.
double WallOcclusionByQuadrature(double d, double halfWidth, double height) {
  const int n = 1024;
  long hits = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double u1 = (i + 0.5) / n, u2 = (j + 0.5) / n;
      const double s = std::sqrt(u1), phi = 2 * kPi * u2;
      const DVec3 w(s * std::cos(phi), s * std::sin(phi), std::sqrt(1 - u1));
      if (w.x <= 0) continue;
      const double t = d / w.x;
      hits += std::abs(t * w.y) <= halfWidth && t * w.z <= height;
    }
  return double(hits) / (double(n) * n);
}

TEST(PointBased, AWallOfHeightHAtDistanceDAgainstTheClosedForm) {
  // Disks on the wall x = d facing the point, y in [-10, 10], z in (0, h].
  const float d = 0.5f, h = 1, step = 0.025f;
  std::vector<Surfel> s;
  for (float z = step / 2; z < h; z += step)
    for (float y = -10 + step / 2; y < 10; y += step) s.push_back({Vec3(d, y, z), Vec3(-1, 0, 0), step * step, Vec3(0)});
  const SurfelTree tree = SurfelTree::Build(std::move(s));
  const double reference = WallOcclusionByQuadrature(d, 10, h);
  // The infinitely wide wall: 1/2 (1 - d / sqrt(d^2 + h^2)); 10 wide is close.
  EXPECT_NEAR(reference, 0.5 * (1 - d / std::sqrt(d * d + h * h)), 0.01);
  EXPECT_NEAR(ShadeOne(tree, Vec3(0), Vec3(0, 0, 1)).occlusion, reference, 0.02);
}

// Brute force: cosine-weighted rays through every disk (two-sided), for a
// point at the origin with normal +z.
double RayCastOcclusion(const std::vector<Surfel>& disks, const Vec3& P, int rays) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uni(0, 1);
  int blocked = 0;
  const int side = int(std::sqrt(double(rays)));
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      const float u1 = (float(i) + uni(rng)) / float(side), u2 = (float(j) + uni(rng)) / float(side);
      const float s = std::sqrt(u1), phi = 2 * kPiF * u2;
      const Vec3 w(s * std::cos(phi), s * std::sin(phi), std::sqrt(1 - u1));
      for (const Surfel& disk : disks) {
        const float dn = glm::dot(w, disk.normal);
        if (std::abs(dn) < 1e-8f) continue;
        const float t = glm::dot(disk.position - P, disk.normal) / dn;
        if (t <= 0) continue;
        const Vec3 q = P + t * w - disk.position;
        if (glm::dot(q, q) <= disk.area / kPiF) {
          ++blocked;
          break;
        }
      }
    }
  return double(blocked) / double(side * side);
}

TEST(PointBased, RandomDisksAgreeWithABruteForceRayCast) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> uni(-1, 1);
  std::vector<Surfel> disks;
  for (int i = 0; i < 400; ++i) {
    const Vec3 p(2 * uni(rng), 2 * uni(rng), 1.5f + uni(rng));
    const Vec3 n = glm::normalize(Vec3(uni(rng), uni(rng), uni(rng)) + Vec3(0, 0, 1e-3f));
    const float r = 0.05f + 0.1f * (uni(rng) + 1);
    disks.push_back({p, n, kPiF * r * r, Vec3(0)});
  }
  const SurfelTree tree = SurfelTree::Build(disks);
  double sum = 0, worst = 0;
  const int points = 12;
  for (int k = 0; k < points; ++k) {
    const Vec3 P(0.3f * uni(rng), 0.3f * uni(rng), 0);
    const double ref = RayCastOcclusion(disks, P, 16384);
    const double got = ShadeOne(tree, P, Vec3(0, 0, 1)).occlusion, err = std::abs(got - ref);
    sum += err, worst = std::max(worst, err);
  }
  std::printf("point-based vs ray-cast disks: mean error %.4f, max error %.4f over %d points\n", sum / points, worst,
              points);
  // 400 disks crossing each other at random are the hard case (which
  // overlaps are one surface?); surfaces that tile do better (above).
  EXPECT_LT(sum / points, 0.05);
  EXPECT_LT(worst, 0.06);
}

TEST(PointBased, ClustersAgreeWithDrawingEveryDisk) {
  // A floor and a tilted wall far from the point: most disks become clusters.
  std::vector<Surfel> s = DiskCloud(4, 3, Vec3(0, 0, -1), 0.05f, Vec3(0.2f, 0.8f, 0.4f));
  for (float z = 0.05f; z < 3; z += 0.1f)
    for (float y = -4; y < 4; y += 0.1f) s.push_back({Vec3(1.5f, y, z), glm::normalize(Vec3(-1, 0, -0.2f)), 0.01f, Vec3(1, 0, 0)});
  const SurfelTree tree = SurfelTree::Build(std::move(s));
  PointBasedOptions exact;
  exact.maxSolidAngle = 0;  // every disk drawn
  for (const Vec3 P : {Vec3(0), Vec3(-1, 0.5f, 0.2f), Vec3(0.7f, -2, 1)}) {
    PointBasedShader fast({}), slow(exact);
    const PointBasedResult a = fast.Shade(tree, P, Vec3(0, 0, 1)), b = slow.Shade(tree, P, Vec3(0, 0, 1));
    EXPECT_GT(fast.counts().clusters, 0u);
    EXPECT_EQ(slow.counts().clusters, 0u);
    EXPECT_LT(fast.counts().disks + fast.counts().clusters, slow.counts().disks / 4);
    EXPECT_NEAR(a.occlusion, b.occlusion, 0.02);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.indirect[c], b.indirect[c], 0.02);
  }
}

TEST(PointBased, AGridOfPointsSharesItsFarFieldAndAgreesWithShadingOneByOne) {
  // A floor and a wall meeting at a corner, with a far back wall: a 16 x 16
  // grid of floor points near the corner (and two bad ones) shaded
  // together and one at a time.
  std::vector<Surfel> s = DiskCloud(3, 0, Vec3(0, 0, 1), 0.02f, Vec3(0.5f));
  for (float z = 0.01f; z < 1; z += 0.02f)
    for (float y = -2; y < 2; y += 0.02f) {
      s.push_back({Vec3(0.3f, y, z), Vec3(-1, 0, 0), 0.0004f, Vec3(1, 0, 0)});
      s.push_back({Vec3(-2.5f, y, z), Vec3(1, 0, 0), 0.0004f, Vec3(0, 1, 0)});
    }
  const SurfelTree tree = SurfelTree::Build(std::move(s));
  std::vector<Vec3> P, N;
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 16; ++i) P.push_back(Vec3(0.1f + 0.005f * float(i), 0.005f * float(j), 0)), N.push_back(Vec3(0, 0, 2));
  P.push_back(Vec3(0)), N.push_back(Vec3(0));
  P.push_back(Vec3(NAN)), N.push_back(Vec3(0, 0, 1));
  PointBasedShader together({}), alone({});
  std::vector<PointBasedResult> many(P.size());
  together.ShadeMany(tree, P.data(), N.data(), P.size(), many.data());
  double worst = 0, mean = 0;
  for (size_t i = 0; i < 256; ++i) {
    const PointBasedResult one = alone.Shade(tree, P[i], N[i]);
    worst = std::max(worst, double(std::abs(one.occlusion - many[i].occlusion)));
    for (int c = 0; c < 3; ++c) worst = std::max(worst, double(std::abs(one.indirect[c] - many[i].indirect[c])));
    mean += std::abs(one.occlusion - many[i].occlusion) / 256;
    EXPECT_GT(many[i].occlusion, 0.1f) << i;  // the wall beside them
    EXPECT_GT(many[i].indirect.x, many[i].indirect.y) << i;  // the near wall is red
  }
  std::printf("grid of points shaded together vs one by one: mean difference %.4f, max %.4f\n", mean, worst);
  EXPECT_LT(mean, 0.003);
  EXPECT_LT(worst, 0.01);
  EXPECT_EQ(many[256].occlusion, 0.0f);
  EXPECT_EQ(many[257].occlusion, 0.0f);
  EXPECT_EQ(together.counts().points, P.size());
  // The same disks and clusters drawn; the far field's nodes looked at
  // once per group instead of once per point.
  EXPECT_EQ(together.counts().clusters, alone.counts().clusters);
  EXPECT_EQ(together.counts().disks, alone.counts().disks);
  std::printf("nodes looked at: %llu together, %llu one by one\n", (unsigned long long)together.counts().nodes,
              (unsigned long long)alone.counts().nodes);
  EXPECT_LT(together.counts().nodes, alone.counts().nodes / 2);
}

TEST(PointBased, AGroupWhoseWholeFieldIsFarDrawsItOnce) {
  // Floor points facing up under a small far disk: every node is hidden
  // (the floor) or far for the whole group, so no node is left for each
  // point to open. The group must then draw its far clusters alone, not
  // walk the whole tree again as well (which drew the far disk twice).
  std::vector<Surfel> s = DiskCloud(2, 0, Vec3(0, 0, 1), 0.05f, Vec3(0.5f));
  for (const Surfel& d : DiskCloud(0.5f, 20, Vec3(0, 0, -1), 0.05f, Vec3(1, 0, 0))) s.push_back(d);
  const SurfelTree tree = SurfelTree::Build(std::move(s));
  std::vector<Vec3> P, N;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) P.push_back(Vec3(0.01f * float(i), 0.01f * float(j), 0)), N.push_back(Vec3(0, 0, 1));
  PointBasedShader together({}), alone({});
  std::vector<PointBasedResult> many(P.size());
  together.ShadeMany(tree, P.data(), N.data(), P.size(), many.data());
  // The disk of radius 0.5 at height 20 straight above: form factor
  // r^2 / (r^2 + h^2).
  const double formFactor = 0.25 / (0.25 + 400.0);
  for (size_t i = 0; i < P.size(); ++i) {
    const PointBasedResult one = alone.Shade(tree, P[i], N[i]);
    EXPECT_NEAR(many[i].occlusion, one.occlusion, 1e-4) << i;
    EXPECT_NEAR(many[i].occlusion, formFactor, 0.3 * formFactor) << i;
  }
}

TEST(PointBased, UnoccludedMaxdistConeangleAndBadNormals) {
  const SurfelTree tree = SurfelTree::Build(DiskCloud(1, 2, Vec3(0, 0, -1), 0.02f));
  // Below the tangent plane: nothing is seen.
  EXPECT_EQ(ShadeOne(tree, Vec3(0), Vec3(0, 0, -1)).occlusion, 0.0f);
  PointBasedOptions o;
  o.maxDist = 1.5f;
  EXPECT_EQ(ShadeOne(tree, Vec3(0), Vec3(0, 0, 1), o).occlusion, 0.0f);
  // A cone of 20 degrees inside the disk's 26.6: fully occluded.
  o = {};
  o.coneAngle = 20 * kPiF / 180;
  EXPECT_NEAR(ShadeOne(tree, Vec3(0), Vec3(0, 0, 1), o).occlusion, 1, 0.02);
  // The environment colour fills what is not covered.
  o = {};
  o.environment = Vec3(1);
  EXPECT_NEAR(ShadeOne(tree, Vec3(0), Vec3(0, 0, 1), o).indirect.y, 1 - 0.2, 0.02);
  EXPECT_EQ(ShadeOne(tree, Vec3(0), Vec3(0)).occlusion, 0.0f);
  EXPECT_EQ(ShadeOne(tree, Vec3(0), Vec3(NAN)).occlusion, 0.0f);
  o = {};
  o.bias = NAN;
  EXPECT_EQ(ShadeOne(tree, Vec3(0), Vec3(0, 0, 1), o).occlusion, 0.0f);
  o = {};
  o.coneAngle = NAN, o.maxDist = NAN;  // defined, whatever it is
  const float odd = ShadeOne(tree, Vec3(0), Vec3(0, 0, 1), o).occlusion;
  EXPECT_TRUE(odd >= 0 && odd <= 1) << odd;
  EXPECT_EQ(ShadeOne(SurfelTree::Build({}), Vec3(0), Vec3(0, 0, 1)).occlusion, 0.0f);
  // Degenerate disks are left out of the tree.
  const SurfelTree bad = SurfelTree::Build({{Vec3(NAN), Vec3(0, 0, 1), 1, Vec3(0)}, {Vec3(0), Vec3(0), 1, Vec3(0)},
                                            {Vec3(0), Vec3(0, 0, 1), -1, Vec3(0)}});
  EXPECT_TRUE(bad.empty());
}

struct Recorder : ErrorHandler {
  std::mutex mutex;
  std::vector<std::string> messages;
  void Report(const Diagnostic& d) override {
    std::lock_guard<std::mutex> lock(mutex);
    messages.push_back(d.ToString());
  }
};

std::string TempPath(const std::string& name) {
  return testing::TempDir() + "pointbased-" + std::to_string(getpid()) + "-" + name;
}

TEST(PointBasedFiles, ACloudOfAreaAndRadiosityIsReadOnceAndAMissingOneWarnsOnce) {
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  ForgetSurfelClouds();
  PtcCloud cloud;
  ASSERT_TRUE(cloud.header.AddVariable(PtcType::Float, "_area").ok());
  ASSERT_TRUE(cloud.header.AddVariable(PtcType::Color, "_radiosity").ok());
  cloud.channels.resize(2);
  for (const Surfel& s : DiskCloud(1, 1, Vec3(0, 0, -1), 0.05f)) {
    cloud.positions.push_back(s.position), cloud.normals.push_back(s.normal), cloud.radii.push_back(0.03f);
    cloud.channels[0].push_back(s.area);
    for (float c : {0.5f, 0.25f, 1.0f}) cloud.channels[1].push_back(c);
  }
  const std::string path = TempPath("disk.ptc");
  ASSERT_TRUE(SavePtc(path, cloud).ok());
  auto tree = OpenSurfelCloud(path);
  ASSERT_TRUE(tree);
  EXPECT_EQ(OpenSurfelCloud(path), tree);  // cached
  EXPECT_EQ(tree->surfels().size(), cloud.size());
  EXPECT_NEAR(tree->nodes()[0].area, 0.0025 * double(cloud.size()), 1e-3);
  const PointBasedResult r = ShadeOne(*tree, Vec3(0), Vec3(0, 0, 1));
  EXPECT_NEAR(r.occlusion, 0.5, 0.02);
  EXPECT_NEAR(r.indirect.z, 0.5, 0.02);
  EXPECT_TRUE(rec.messages.empty());

  EXPECT_EQ(OpenSurfelCloud(TempPath("nothere.ptc")), nullptr);
  EXPECT_EQ(OpenSurfelCloud(TempPath("nothere.ptc")), nullptr);
  ASSERT_EQ(rec.messages.size(), 1u);
  EXPECT_NE(rec.messages[0].find("nothere.ptc: no such file (occlusion 0"), std::string::npos) << rec.messages[0];

  // Without "_area" the radii give the areas, with one warning.
  PtcCloud plain;
  plain.positions = cloud.positions, plain.normals = cloud.normals, plain.radii = cloud.radii;
  const std::string plainPath = TempPath("plain.ptc");
  ASSERT_TRUE(SavePtc(plainPath, plain).ok());
  auto radii = OpenSurfelCloud(plainPath);
  ASSERT_TRUE(radii);
  EXPECT_NEAR(radii->surfels()[0].area, kPiF * 0.03f * 0.03f, 1e-7);
  ASSERT_EQ(rec.messages.size(), 2u);
  EXPECT_NE(rec.messages[1].find("no \"_area\" channel"), std::string::npos);
  std::filesystem::remove(path), std::filesystem::remove(plainPath);
  ForgetSurfelClouds();
}

}  // namespace
}  // namespace shl::pointbased
