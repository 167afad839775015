#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <mutex>
#include <random>

#include "brickmap/brickmap.h"
#include "brickmap/format.h"
#include "util/parallel.h"

namespace shl {
namespace {

using Field = std::function<float(const Vec3&)>;

// One point at the centre of every finest voxel of level `depth` in the unit
// cube, with radius half a voxel, so each voxel of every level holds a
// symmetric set of points around its centre.
PointSet Lattice(int depth, const Field& f) {
  PointSet s;
  s.name = "lattice";
  s.channels = {{"value", ChannelType::Float}};
  const int n = kBrickRes << depth;
  const float r = 0.5f / float(n);
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const Vec3 p((x + 0.5f) / n, (y + 0.5f) / n, (z + 0.5f) / n);
        s.positions.push_back(p);
        s.normals.push_back(Vec3(0, 0, 1));
        s.radii.push_back(r);
        s.data.push_back(f(p));
      }
  return s;
}

BuildOptions UnitCube(float maxError) {
  BuildOptions o;
  o.maxError = maxError;
  o.bounds = std::make_pair(DVec3(0.0), DVec3(1.0));
  return o;
}

BrickMapData Build(const PointSet& s, const BuildOptions& o) {
  auto d = BuildBrickMap(std::span<const PointSet>(&s, 1), o);
  EXPECT_TRUE(d) << d.message();
  return std::move(d).value();
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("shl_bkm_test_" + std::to_string(getpid()) + "_" + name)).string();
}

std::vector<uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Points on a sphere of radius 0.4 around (0.5, 0.5, 0.5).
PointSet Sphere(int count, float radius, const std::vector<Channel>& channels,
                const std::function<void(const Vec3&, float*)>& f, uint32_t seed = 1) {
  PointSet s;
  s.name = "sphere";
  s.channels = channels;
  const int stride = s.Stride();
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  std::vector<float> v(stride);
  for (int i = 0; i < count; ++i) {
    Vec3 n(g(rng), g(rng), g(rng));
    n = glm::normalize(n);
    const Vec3 p = Vec3(0.5f) + 0.4f * n;
    s.positions.push_back(p);
    s.normals.push_back(n);
    s.radii.push_back(radius);
    f(p, v.data());
    s.data.insert(s.data.end(), v.begin(), v.end());
  }
  return s;
}

TEST(BrickMapBuild, ConstantFieldAtEveryLevel) {
  const PointSet s = Lattice(2, [](const Vec3&) { return 0.7f; });
  auto map = BrickMap::FromData(Build(s, UnitCube(0.004f)));
  // A constant needs nothing but the root.
  EXPECT_EQ(map->Info().levels, 1);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    for (float radius : {0.f, 0.001f, 0.01f, 0.03f, 0.2f})
      for (bool lerp : {false, true}) {
        float v = -1;
        ASSERT_TRUE(map->Lookup(p, Vec3(0, 0, 1), radius, lerp, &v));
        EXPECT_NEAR(v, 0.7f, 1e-6f);
      }
  }
}

TEST(BrickMapBuild, LinearFieldAtEveryLevel) {
  auto f = [](const Vec3& p) { return 1.f + 2.f * p.x - 3.f * p.y + 0.5f * p.z; };
  const PointSet s = Lattice(2, f);
  auto map = BrickMap::FromData(Build(s, UnitCube(0.f)));
  ASSERT_EQ(map->Info().levels, 3);
  std::mt19937 rng(4);
  for (int level = 0; level < 3; ++level) {
    // Inside the span of voxel centres trilinear interpolation is exact.
    const float half = 0.5f / float(kBrickRes << level);
    std::uniform_real_distribution<float> u(half, 1.f - half);
    const float radius = float(map->Info().VoxelSize(level) / 2);
    for (int i = 0; i < 300; ++i) {
      const Vec3 p(u(rng), u(rng), u(rng));
      float a = 0, b = 0;
      ASSERT_TRUE(map->LookupLevel(p, Vec3(0, 0, 1), level, &a));
      ASSERT_TRUE(map->Lookup(p, Vec3(0, 0, 1), radius, false, &b));
      EXPECT_NEAR(a, f(p), 2e-5f) << "level " << level << " at " << p.x << "," << p.y << "," << p.z;
      EXPECT_EQ(a, b);
    }
  }
}

TEST(BrickMapBuild, CoarserLevelsAverageFinerOnes) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  const PointSet s = Lattice(2, [&](const Vec3&) { return u(rng); });  // noise: nothing is pruned
  auto map = BrickMap::FromData(Build(s, UnitCube(0.004f)));
  ASSERT_EQ(map->Info().levels, 3);
  for (int level = 0; level < 2; ++level) {
    const int res = kBrickRes << level;
    for (int z = 0; z < res; ++z)
      for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x) {
          const DVec3 c = (DVec3(x, y, z) + 0.5) / double(res);
          BrickMap::VoxelHit hit;
          float parent = 0;
          ASSERT_TRUE(map->FindVoxel(c, level, hit, &parent));
          ASSERT_TRUE(hit.occupied);
          ASSERT_EQ(hit.voxelLevel, level);
          double sum = 0;
          for (int k = 0; k < 8; ++k) {
            const DVec3 cc = (2.0 * DVec3(x, y, z) + DVec3(k & 1, (k >> 1) & 1, k >> 2) + 0.5) / (2.0 * res);
            float child = 0;
            ASSERT_TRUE(map->FindVoxel(cc, level + 1, hit, &child));
            ASSERT_EQ(hit.voxelLevel, level + 1);
            sum += child;
          }
          EXPECT_NEAR(parent, sum / 8, 1e-5);
        }
  }
}

TEST(BrickMapBuild, SmoothFieldErrorBelowMaxError) {
  auto f = [](const Vec3& p, float* v) { v[0] = 1.f + 0.25f * std::sin(3 * p.x) * std::cos(2 * p.y) + 0.1f * p.z; };
  const PointSet s = Sphere(200000, 0.004f, {{"value", ChannelType::Float}}, f);
  BuildOptions exact;
  exact.maxError = 0.f;
  BuildOptions pruned;
  pruned.maxError = 0.004f;
  auto full = BrickMap::FromData(Build(s, exact));
  auto map = BrickMap::FromData(Build(s, pruned));
  uint64_t fullBricks = 0, bricks = 0;
  for (auto b : full->Info().bricksPerLevel) fullBricks += b;
  for (auto b : map->Info().bricksPerLevel) bricks += b;
  EXPECT_LT(bricks, fullBricks / 2) << "maxerror should prune a smooth field";
  float scale = 0;
  for (float v : s.data) scale = std::max(scale, std::abs(v));
  double worstPruning = 0, worstInput = 0;
  for (size_t i = 0; i < s.Size(); i += 37) {
    float a = 0, b = 0;
    ASSERT_TRUE(map->Lookup(s.positions[i], s.normals[i], s.radii[i], true, &a));
    ASSERT_TRUE(full->Lookup(s.positions[i], s.normals[i], s.radii[i], true, &b));
    worstPruning = std::max(worstPruning, double(std::abs(a - b)) / scale);
    worstInput = std::max(worstInput, double(std::abs(a - s.data[i])) / scale);
  }
  EXPECT_LE(worstPruning, 0.004);
  EXPECT_LE(worstInput, 0.004);
}

TEST(BrickMapLookup, FilterRadiusZeroIsFinestVoxel) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  const PointSet s = Lattice(2, [&](const Vec3&) { return u(rng); });
  auto map = BrickMap::FromData(Build(s, UnitCube(0.004f)));
  for (int i = 0; i < 500; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    float v = 0, voxel = 0;
    ASSERT_TRUE(map->Lookup(p, Vec3(0), 0.f, false, &v));
    BrickMap::VoxelHit hit;
    ASSERT_TRUE(map->FindVoxel(DVec3(p), 2, hit, &voxel));
    EXPECT_EQ(hit.voxelLevel, 2);
    EXPECT_EQ(v, voxel);
    // No interpolation: every point of the voxel gives the same value.
    const Vec3 q = (Vec3(hit.voxel) + Vec3(u(rng), u(rng), u(rng))) / 32.f;
    float w = 0;
    ASSERT_TRUE(map->Lookup(q, Vec3(0), 0.f, true, &w));
    EXPECT_EQ(v, w);
  }
}

TEST(BrickMapLookup, LerpBlendsTwoLevels) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  const PointSet s = Lattice(2, [&](const Vec3& p) { return std::sin(9 * p.x) + u(rng) * 0.1f; });
  auto map = BrickMap::FromData(Build(s, UnitCube(0.f)));
  const BrickMapInfo& info = map->Info();
  for (int i = 0; i < 300; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    float l1 = 0, l2 = 0, at1 = 0, at2 = 0, mid = 0, midNoLerp = 0;
    ASSERT_TRUE(map->LookupLevel(p, Vec3(0), 1, &l1));
    ASSERT_TRUE(map->LookupLevel(p, Vec3(0), 2, &l2));
    // lerp at exactly a level's radius is that level alone.
    ASSERT_TRUE(map->Lookup(p, Vec3(0), float(info.VoxelSize(1) / 2), true, &at1));
    ASSERT_TRUE(map->Lookup(p, Vec3(0), float(info.VoxelSize(2) / 2), true, &at2));
    EXPECT_NEAR(at1, l1, 1e-6f);
    EXPECT_NEAR(at2, l2, 1e-6f);
    // Halfway in log2 between levels 1 and 2: the mean of the two.
    const float r = float(info.VoxelSize(1) / 2 / std::sqrt(2.0));
    ASSERT_TRUE(map->Lookup(p, Vec3(0), r, true, &mid));
    EXPECT_NEAR(mid, 0.5f * (l1 + l2), 1e-5f);
    // Without lerp the nearest level (rounding up at one half) is used alone.
    ASSERT_TRUE(map->Lookup(p, Vec3(0), r * 1.01f, false, &midNoLerp));
    EXPECT_EQ(midNoLerp, l1);
    // Filter radii beyond either end clamp to the root and the finest level.
    float huge = 0, l0 = 0, tiny = 0;
    ASSERT_TRUE(map->LookupLevel(p, Vec3(0), 0, &l0));
    ASSERT_TRUE(map->Lookup(p, Vec3(0), 10.f, true, &huge));
    ASSERT_TRUE(map->Lookup(p, Vec3(0), 1e-6f, true, &tiny));
    EXPECT_EQ(huge, l0);
    EXPECT_EQ(tiny, l2);
  }
}

// On a pruned map (levels snapped and fallen back to, stand-ins) with
// normals, lerp is still the blend of the two levels' own lookups.
TEST(BrickMapLookup, LerpOnPrunedMapBlendsTheTwoLevelLookups) {
  const PointSet s = Sphere(40000, 0.004f, {{"value", ChannelType::Float}},
                            [](const Vec3& p, float* v) { v[0] = 2.f + std::sin(20 * p.x) * std::cos(9 * p.z); });
  BuildOptions o;
  o.maxError = 0.02f;
  auto map = BrickMap::FromData(Build(s, o));
  const BrickMapInfo& info = map->Info();
  ASSERT_GE(info.levels, 4);
  std::mt19937 rng(11);
  std::uniform_int_distribution<size_t> pick(0, s.Size() - 1);
  std::uniform_real_distribution<float> unit(-1.f, 1.f);
  std::uniform_real_distribution<double> level(0.05, info.levels - 1.05);
  int blended = 0;
  for (int i = 0; i < 3000; ++i) {
    const size_t k = pick(rng);
    const Vec3 p = s.positions[k] + 0.003f * Vec3(unit(rng), unit(rng), unit(rng));
    const Vec3 n = i % 2 ? s.normals[k] : Vec3(0.f);
    const double l = level(rng);
    const float r = float(info.VoxelSize(0) / 2 / std::exp2(l));
    const double exact = std::log2(info.VoxelSize(0) / (2.0 * double(r)));
    const int d0 = int(std::floor(exact));
    const float t = float(exact - d0);
    float coarse = 0, fine = 0, got = 0;
    const bool hasFine = map->LookupLevel(p, n, d0 + 1, &fine);
    const bool hasCoarse = map->LookupLevel(p, n, d0, &coarse);
    ASSERT_EQ(map->Lookup(p, n, r, true, &got), hasFine) << i;
    if (!hasFine) continue;
    const float expected = hasCoarse ? (1.f - t) * coarse + t * fine : fine;
    ASSERT_NEAR(got, expected, 1e-6f * std::abs(expected)) << "query " << i << " level " << exact;
    blended += hasCoarse && coarse != fine;
  }
  EXPECT_GT(blended, 1000);
}

TEST(BrickMapLookup, FallsBackToCoarserLevels) {
  // Fine points only in one octant; coarse points everywhere.
  PointSet s;
  s.channels = {{"value", ChannelType::Float}};
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int i = 0; i < 8000; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const bool fine = p.x < 0.5f && p.y < 0.5f && p.z < 0.5f;
    if (!fine && i % 2) continue;
    s.positions.push_back(p);
    s.normals.push_back(Vec3(0));
    s.radii.push_back(fine ? 0.5f / 64 : 0.5f / 8);
    s.data.push_back(fine ? 2.f + 0.5f * p.x : 1.f);
  }
  auto map = BrickMap::FromData(Build(s, UnitCube(0.f)));
  ASSERT_EQ(map->Info().levels, 4);
  float v = 0;
  // Finest filter far from the fine octant: the coarse level answers.
  ASSERT_TRUE(map->Lookup(Vec3(0.9f, 0.9f, 0.9f), Vec3(0), 1e-5f, false, &v));
  EXPECT_NEAR(v, 1.f, 1e-6f);
  ASSERT_TRUE(map->Lookup(Vec3(0.9f, 0.9f, 0.9f), Vec3(0), 0.f, false, &v));
  EXPECT_NEAR(v, 1.f, 1e-6f);
  // Inside it, sparse fine voxels fall back to whichever level has data.
  ASSERT_TRUE(map->Lookup(Vec3(0.2f, 0.2f, 0.2f), Vec3(0), 1e-5f, false, &v));
  EXPECT_NEAR(v, 2.1f, 0.1f);
  // Nothing at all far outside the cube.
  EXPECT_FALSE(map->Lookup(Vec3(5.f), Vec3(0), 0.01f, true, &v));
  EXPECT_EQ(v, 0.f);
  for (float far : {1e30f, -1e30f, std::numeric_limits<float>::infinity()})
    for (float radius : {0.f, 1e-6f, 0.01f, 1e30f}) {
      EXPECT_FALSE(map->Lookup(Vec3(far, 0.5f, 0.5f), Vec3(0), radius, true, &v));
      EXPECT_FALSE(map->LookupLevel(Vec3(0.5f, far, 0.5f), Vec3(0), 3, &v));
    }
}

TEST(BrickMapLookup, NormalAgreementWeighting) {
  // Two sheets 1/4 voxel apart facing away from each other: +z says 1, -z says 0.
  PointSet s;
  s.channels = {{"value", ChannelType::Float}};
  const int n = 64;
  for (int sheet = 0; sheet < 2; ++sheet)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        s.positions.push_back(Vec3((x + 0.5f) / n, (y + 0.5f) / n, sheet ? 0.5f + 0.5f / n : 0.5f - 0.5f / n));
        s.normals.push_back(Vec3(0, 0, sheet ? 1.f : -1.f));
        s.radii.push_back(0.5f / n);
        s.data.push_back(sheet ? 1.f : 0.f);
      }
  BuildOptions o = UnitCube(0.f);
  auto map = BrickMap::FromData(Build(s, o));
  const Vec3 p(0.5f, 0.5f, 0.5f);
  float up = 0, down = 0, any = 0;
  ASSERT_TRUE(map->Lookup(p, Vec3(0, 0, 1), 0.5f / n, false, &up));
  ASSERT_TRUE(map->Lookup(p, Vec3(0, 0, -1), 0.5f / n, false, &down));
  ASSERT_TRUE(map->Lookup(p, Vec3(0), 0.5f / n, false, &any));
  EXPECT_NEAR(up, 1.f, 1e-6f);
  EXPECT_NEAR(down, 0.f, 1e-6f);
  EXPECT_NEAR(any, 0.5f, 1e-6f);
  // Without geometry there is nothing to weight by.
  o.omitGeometry = true;
  auto flat = BrickMap::FromData(Build(s, o));
  ASSERT_TRUE(flat->Lookup(p, Vec3(0, 0, 1), 0.5f / n, false, &up));
  EXPECT_NEAR(up, 0.5f, 1e-6f);
}

std::vector<Channel> AllTypes() {
  return {{"f", ChannelType::Float},   {"Cs", ChannelType::Color},  {"P2", ChannelType::Point},
          {"dir", ChannelType::Vector}, {"N2", ChannelType::Normal}, {"xform", ChannelType::Matrix}};
}

void AllTypesField(const Vec3& p, float* v) {
  for (int i = 0; i < 29; ++i) v[i] = std::sin(p.x + float(i)) + 0.1f * float(i) * p.y - p.z;
}

TEST(BrickMapFile, ChannelsRoundTrip) {
  const PointSet s = Sphere(20000, 0.01f, AllTypes(), AllTypesField);
  ASSERT_EQ(s.Stride(), 29);
  for (bool omit : {false, true}) {
    BuildOptions o;
    o.omitGeometry = omit;
    BrickMapData data = Build(s, o);
    const std::string path = TempPath(omit ? "rt_omit.bkm" : "rt.bkm");
    ASSERT_TRUE(WriteBrickMap(path, data).ok());
    auto memory = BrickMap::FromData(data);
    auto file = BrickMap::Open(path, {.loadAll = true});
    ASSERT_TRUE(file) << file.message();
    const BrickMapInfo& a = memory->Info();
    const BrickMapInfo& b = (*file)->Info();
    EXPECT_EQ(a.channels, b.channels);
    EXPECT_EQ(b.channels, AllTypes());
    EXPECT_EQ(a.stride, b.stride);
    EXPECT_EQ(a.hasNormals, !omit);
    EXPECT_EQ(b.hasNormals, !omit);
    EXPECT_EQ(a.levels, b.levels);
    EXPECT_EQ(a.bricksPerLevel, b.bricksPerLevel);
    EXPECT_EQ(a.voxelsPerLevel, b.voxelsPerLevel);
    EXPECT_EQ(a.origin, b.origin);
    EXPECT_EQ(a.size, b.size);
    EXPECT_EQ(b.fileSize, std::filesystem::file_size(path));
    EXPECT_EQ(b.ChannelOffset("xform"), 13);
    std::mt19937 rng(9);
    std::uniform_int_distribution<size_t> pick(0, s.Size() - 1);
    for (int i = 0; i < 500; ++i) {
      const size_t k = pick(rng);
      float va[29], vb[29];
      ASSERT_TRUE(memory->Lookup(s.positions[k], s.normals[k], 0.02f, true, va));
      ASSERT_TRUE((*file)->Lookup(s.positions[k], s.normals[k], 0.02f, true, vb));
      for (int c = 0; c < 29; ++c) ASSERT_EQ(va[c], vb[c]);
      // Each channel carries its own data.
      float ref[29];
      AllTypesField(s.positions[k], ref);
      for (int c = 0; c < 29; ++c) EXPECT_NEAR(vb[c], ref[c], 0.05f) << c;
    }
    std::filesystem::remove(path);
  }
}

TEST(BrickMapFile, OmitGeometryMakesSmallerFiles) {
  const PointSet s = Sphere(20000, 0.01f, {{"value", ChannelType::Float}},
                            [](const Vec3& p, float* v) { v[0] = p.x; });
  BuildOptions o;
  const std::string a = TempPath("geo.bkm"), b = TempPath("nogeo.bkm");
  ASSERT_TRUE(WriteBrickMap(a, Build(s, o)).ok());
  o.omitGeometry = true;
  ASSERT_TRUE(WriteBrickMap(b, Build(s, o)).ok());
  EXPECT_LT(std::filesystem::file_size(b), std::filesystem::file_size(a));
  std::filesystem::remove(a);
  std::filesystem::remove(b);
}

TEST(BrickMapCache, TinyCacheMatchesFullLoad) {
  const PointSet s = Sphere(50000, 0.005f, {{"value", ChannelType::Float}, {"Cs", ChannelType::Color}},
                            [](const Vec3& p, float* v) {
                              v[0] = std::sin(20 * p.x);
                              v[1] = p.y, v[2] = p.z * p.z, v[3] = std::cos(7 * p.x * p.y);
                            });
  const std::string path = TempPath("cache.bkm");
  ASSERT_TRUE(WriteBrickMap(path, Build(s, {})).ok());
  auto full = BrickMap::Open(path, {.cacheMB = 1024, .loadAll = true});
  auto tiny = BrickMap::Open(path, {.cacheMB = 0.01});
  ASSERT_TRUE(full && tiny);
  std::mt19937 rng(10);
  std::uniform_int_distribution<size_t> pick(0, s.Size() - 1);
  std::uniform_real_distribution<float> radius(0.f, 0.05f);
  struct Query {
    Vec3 p, n;
    float r;
  };
  std::vector<Query> queries;
  for (int i = 0; i < 20000; ++i) {
    const size_t k = pick(rng);
    queries.push_back({s.positions[k], s.normals[k], i % 5 == 0 ? 0.f : radius(rng)});
  }
  std::vector<float> expected(queries.size() * 4), got(queries.size() * 4);
  for (size_t i = 0; i < queries.size(); ++i)
    (*full)->Lookup(queries[i].p, queries[i].n, queries[i].r, true, &expected[i * 4]);
  // Several threads share the tiny cache.
  ParallelFor(0, int64_t(queries.size()), 64, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) (*tiny)->Lookup(queries[i].p, queries[i].n, queries[i].r, true, &got[i * 4]);
  });
  EXPECT_EQ(expected, got);
  EXPECT_LE((*tiny)->CachedBytes(), size_t(0.01 * 1048576) + 16 * 64 * 1024);
  EXPECT_LT((*tiny)->CachedBytes(), (*full)->CachedBytes());
  std::filesystem::remove(path);
}

// The fast lookup path must give exactly the reference path's answers:
// with and without normals, pruned regions (snapping and stand-ins), brick
// borders, points outside the cube, zero and random N, every filter size.
TEST(BrickMapLookup, FastPathEqualsReferenceBitForBit) {
  const PointSet s = Sphere(40000, 0.004f, {{"value", ChannelType::Float}, {"Cs", ChannelType::Color}},
                            [](const Vec3& p, float* v) {
                              v[0] = std::sin(20 * p.x) * std::cos(9 * p.z);
                              v[1] = p.y, v[2] = p.z * p.z, v[3] = std::cos(7 * p.x * p.y);
                            });
  std::mt19937 rng(77);
  std::uniform_int_distribution<size_t> pick(0, s.Size() - 1);
  std::uniform_real_distribution<float> jitter(-0.02f, 0.02f), unit(-1.f, 1.f), radius(0.f, 0.03f);
  int compared = 0;
  for (float maxError : {0.004f, 0.05f})
    for (bool omit : {false, true}) {
      BuildOptions o;
      o.maxError = maxError;
      o.omitGeometry = omit;
      const std::string path = TempPath("fast.bkm");
      ASSERT_TRUE(WriteBrickMap(path, Build(s, o)).ok());
      for (double cacheMB : {1024.0, 0.01}) {
        auto map = BrickMap::Open(path, {.cacheMB = cacheMB});
        ASSERT_TRUE(map) << map.message();
        Vec3 walk = s.positions[0];
        float walkRadius = 0.01f;
        for (int i = 0; i < 10000; ++i) {
          const size_t k = pick(rng);
          Vec3 p = s.positions[k];
          if (i % 3 == 0) p += Vec3(jitter(rng), jitter(rng), jitter(rng));
          if (i % 97 == 0) p = Vec3(unit(rng), unit(rng), unit(rng)) * 1.2f + 0.5f;  // partly outside the cube
          Vec3 n = i % 4 == 0 ? Vec3(0.f) : (i % 4 == 1 ? Vec3(unit(rng), unit(rng), unit(rng)) : s.normals[k]);
          float r = i % 7 == 0 ? 0.f : radius(rng);
          // Every other block of 100 queries walks in small steps at one
          // filter radius, as a renderer's grids do, so the per-thread
          // brick slots and stand-in caches are hit, not only filled.
          if ((i / 100) % 2 == 1) {
            if (i % 100 == 0) {
              walk = s.positions[k];
              walkRadius = radius(rng);
            }
            walk += 0.002f * Vec3(unit(rng), unit(rng), unit(rng));
            p = walk;
            n = glm::normalize(walk - Vec3(0.5f)) + 0.3f * Vec3(unit(rng), unit(rng), unit(rng));
            r = walkRadius;
          }
          const bool lerp = i % 2 == 0;
          float fast[4], ref[4];
          // Alternate the two fast variants (with and without the popcount instruction).
          (*map)->SetLookupPath(i % 5 == 0 ? BrickMap::LookupPath::FastPortable : BrickMap::LookupPath::Fast);
          const bool a = (*map)->Lookup(p, n, r, lerp, fast);
          const int level = i % 6;
          float fastLevel[4], refLevel[4];
          const bool c = (*map)->LookupLevel(p, n, level, fastLevel);
          (*map)->SetLookupPath(BrickMap::LookupPath::Reference);
          const bool b = (*map)->Lookup(p, n, r, lerp, ref);
          const bool d = (*map)->LookupLevel(p, n, level, refLevel);
          ASSERT_EQ(a, b) << i;
          ASSERT_EQ(c, d) << i;
          ASSERT_EQ(std::memcmp(fast, ref, sizeof fast), 0)
              << "query " << i << " maxerror " << maxError << " omit " << omit << " cache " << cacheMB << ": "
              << fast[0] << " vs " << ref[0];
          ASSERT_EQ(std::memcmp(fastLevel, refLevel, sizeof fastLevel), 0) << "query " << i << " level " << level;
          ++compared;
        }
      }
      std::filesystem::remove(path);
    }
  EXPECT_EQ(compared, 8 * 10000);
}

// Wide maps: 27 floats (9 RGB SH coefficients, stand-ins cached) and 52
// (stand-ins computed every time, and handed to the reference path) give
// the reference path's answers too.
TEST(BrickMapLookup, WideMapsFastPathEqualsReference) {
  for (int colors : {9, 17}) {
    std::vector<Channel> channels;
    for (int c = 0; c < colors; ++c) channels.push_back({"c" + std::to_string(c), ChannelType::Color});
    if (colors == 17) channels.push_back({"extra", ChannelType::Float});
    const PointSet s = Sphere(20000, 0.004f, channels, [&](const Vec3& p, float* v) {
      for (int j = 0; j < int(channels.size()) * 3; ++j) v[j] = std::sin((j + 3) * p.x) * std::cos(7 * p.y + j);
    });
    BuildOptions o;
    o.maxError = 0.02f;
    auto map = BrickMap::FromData(Build(s, o));
    const int stride = map->Info().stride;
    ASSERT_EQ(stride, colors == 9 ? 27 : 52);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> unit(-1.f, 1.f);
    Vec3 p = s.positions[0];
    std::vector<float> fast(stride), ref(stride);
    for (int i = 0; i < 3000; ++i) {
      p = i % 300 == 0 ? s.positions[size_t(i) * 5] : p + 0.002f * Vec3(unit(rng), unit(rng), unit(rng));
      const Vec3 n = glm::normalize(p - Vec3(0.5f));
      const float r = 0.002f + 0.001f * float(i / 300);
      map->SetLookupPath(BrickMap::LookupPath::Fast);
      const bool a = map->Lookup(p, n, r, i % 2 == 0, fast.data());
      map->SetLookupPath(BrickMap::LookupPath::Reference);
      const bool b = map->Lookup(p, n, r, i % 2 == 0, ref.data());
      ASSERT_EQ(a, b) << i;
      ASSERT_EQ(std::memcmp(fast.data(), ref.data(), sizeof(float) * stride), 0) << "stride " << stride << " query " << i;
    }
  }
}

// The per-thread caches are keyed by map: two maps over the same points
// (same octree, other values) looked up alternately at the same places must
// each give their own reference answers.
TEST(BrickMapLookup, AlternatingMapsKeepTheirOwnAnswers) {
  const PointSet a = Sphere(20000, 0.004f, {{"value", ChannelType::Float}},
                            [](const Vec3& p, float* v) { v[0] = std::sin(20 * p.x) * std::cos(9 * p.z); });
  PointSet b = a;
  for (float& v : b.data) v = 1.f - 2.f * v;
  std::unique_ptr<BrickMap> maps[2] = {BrickMap::FromData(Build(a, {})), BrickMap::FromData(Build(b, {}))};
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> unit(-1.f, 1.f);
  Vec3 p = a.positions[0];
  int differ = 0;
  for (int i = 0; i < 4000; ++i) {
    p += 0.002f * Vec3(unit(rng), unit(rng), unit(rng));
    const Vec3 n = glm::normalize(p - Vec3(0.5f));
    float fast[2], ref[2];
    for (int m = 0; m < 2; ++m) {
      maps[m]->SetLookupPath(BrickMap::LookupPath::Fast);
      const bool x = maps[m]->Lookup(p, n, 0.004f, i % 2 == 0, &fast[m]);
      maps[m]->SetLookupPath(BrickMap::LookupPath::Reference);
      const bool y = maps[m]->Lookup(p, n, 0.004f, i % 2 == 0, &ref[m]);
      ASSERT_EQ(x, y) << i;
      ASSERT_EQ(std::memcmp(&fast[m], &ref[m], sizeof(float)), 0) << "map " << m << " query " << i;
    }
    differ += fast[0] != fast[1];
  }
  EXPECT_GT(differ, 3900);  // the two maps really answer differently
}

// ---- bad input ----

class Recorder : public ErrorHandler {
 public:
  void Report(const Diagnostic& d) override {
    std::lock_guard<std::mutex> lock(mutex);
    messages.push_back(d.message);
  }
  std::mutex mutex;
  std::vector<std::string> messages;
};

TEST(BrickMapBadInput, BadPointClouds) {
  PointSet empty;
  empty.name = "empty.ptc";
  empty.channels = {{"v", ChannelType::Float}};
  auto e = BuildBrickMap(std::span<const PointSet>(&empty, 1), {});
  ASSERT_FALSE(e);
  EXPECT_EQ(e.message(), "empty.ptc: no points");

  PointSet s = Sphere(100, 0.01f, {{"v", ChannelType::Float}}, [](const Vec3&, float* v) { v[0] = 1; });
  s.name = "bad.ptc";
  PointSet nan = s;
  nan.positions[3].y = std::nanf("");
  auto r1 = BuildBrickMap(std::span<const PointSet>(&nan, 1), {});
  ASSERT_FALSE(r1);
  EXPECT_EQ(r1.message(), "bad.ptc: point 3: position is not finite");
  PointSet zero = s;
  zero.radii[7] = 0.f;
  auto r2 = BuildBrickMap(std::span<const PointSet>(&zero, 1), {});
  ASSERT_FALSE(r2);
  EXPECT_NE(r2.message().find("bad.ptc: point 7: radius 0"), std::string::npos) << r2.message();
  PointSet nanData = s;
  nanData.data[5] = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(BuildBrickMap(std::span<const PointSet>(&nanData, 1), {}));
  PointSet other = s;
  other.name = "other.ptc";
  other.channels[0].name = "w";
  const PointSet two[] = {s, other};
  auto r3 = BuildBrickMap(two, {});
  ASSERT_FALSE(r3);
  EXPECT_NE(r3.message().find("other.ptc: its channels differ"), std::string::npos);
  BuildOptions deep;
  deep.maxDepth = 40;
  EXPECT_FALSE(BuildBrickMap(std::span<const PointSet>(&s, 1), deep));
}

class BadFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const PointSet s = Sphere(3000, 0.01f, {{"v", ChannelType::Float}}, [](const Vec3& p, float* v) { v[0] = p.x; });
    path_ = TempPath("good.bkm");
    ASSERT_TRUE(WriteBrickMap(path_, Build(s, {})).ok());
    bytes_ = ReadBytes(path_);
    std::filesystem::remove(path_);
  }
  std::string OpenError(std::vector<uint8_t> bytes) {
    auto m = BrickMap::OpenMemory(std::move(bytes), "x.bkm", {.loadAll = true});
    return m ? std::string() : m.message();
  }
  void FixHeaderCrc(std::vector<uint8_t>& b) {
    const uint32_t crc = bkm::Crc32(b.data(), 124);
    std::memcpy(&b[124], &crc, 4);
  }
  std::string path_;
  std::vector<uint8_t> bytes_;
};

TEST_F(BadFiles, GoodFileOpens) { EXPECT_EQ(OpenError(bytes_), ""); }

TEST_F(BadFiles, Truncated) {
  for (size_t keep : {size_t(0), size_t(10), size_t(127), size_t(200), bytes_.size() - 1}) {
    std::vector<uint8_t> b(bytes_.begin(), bytes_.begin() + keep);
    const std::string e = OpenError(b);
    EXPECT_NE(e.find("x.bkm: "), std::string::npos) << e;
    if (keep >= 128) {
      EXPECT_NE(e.find("truncated"), std::string::npos) << e;
    }
  }
}

TEST_F(BadFiles, UnknownVersion) {
  auto b = bytes_;
  b[8] = 7;
  FixHeaderCrc(b);
  EXPECT_EQ(OpenError(b), "x.bkm: byte 8: unsupported brick map version 7 (this reader knows 1)");
}

TEST_F(BadFiles, BadMagic) {
  auto b = bytes_;
  b[0] = 'X';
  EXPECT_EQ(OpenError(b), "x.bkm: byte 0: not a brick map (bad magic)");
}

TEST_F(BadFiles, DamagedHeaderTocAndBrick) {
  auto h = bytes_;
  h[60] ^= 0x10;
  EXPECT_EQ(OpenError(h), "x.bkm: byte 124: header is damaged (checksum mismatch)");
  auto t = bytes_;
  t[128 + 20] ^= 1;  // inside the channel table / TOC block
  EXPECT_NE(OpenError(t).find("checksum mismatch"), std::string::npos);
  auto d = bytes_;
  d[d.size() - 3] ^= 0x40;  // inside the last brick
  const std::string e = OpenError(d);
  EXPECT_NE(e.find("x.bkm: byte "), std::string::npos) << e;
  EXPECT_NE(e.find("is damaged (checksum mismatch)"), std::string::npos) << e;
}

TEST_F(BadFiles, DamagedBrickOnDemandReadsAsEmptyAndReportsOnce) {
  auto d = bytes_;
  const uint64_t dataOffset = [&] {
    uint64_t v;
    std::memcpy(&v, &d[104], 8);
    return v;
  }();
  d[dataOffset] ^= 0xff;  // the root brick
  auto damaged = BrickMap::OpenMemory(d, "x.bkm");
  ASSERT_TRUE(damaged) << damaged.message();
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  float v = 1;
  for (int i = 0; i < 3; ++i) EXPECT_FALSE((*damaged)->Lookup(Vec3(0.5f, 0.5f, 0.5f), Vec3(0), 0.f, false, &v));
  EXPECT_EQ(v, 0.f);
  ASSERT_EQ(rec.messages.size(), 1u);
  EXPECT_NE(rec.messages[0].find("brick 0 is damaged"), std::string::npos) << rec.messages[0];
  EXPECT_FALSE((*damaged)->Verify().ok());
}

TEST_F(BadFiles, EveryByteFlipFailsCleanlyOrStillWorks) {
  // Exhaustive single-byte damage of the header and the start of the TOC.
  for (size_t i = 0; i < std::min<size_t>(bytes_.size(), 400); ++i) {
    auto b = bytes_;
    b[i] ^= 0x5a;
    auto m = BrickMap::OpenMemory(b, "x.bkm", {.loadAll = true});
    if (m) {
      float v;
      (*m)->Lookup(Vec3(0.5f), Vec3(0), 0.01f, true, &v);
    } else {
      EXPECT_EQ(m.message().rfind("x.bkm", 0), 0u);
    }
  }
}

TEST(BrickMapFile, MissingFile) {
  auto m = BrickMap::Open("/nonexistent/dir/a.bkm");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.message().rfind("/nonexistent/dir/a.bkm: cannot open", 0), 0u);
}

}  // namespace
}  // namespace shl
