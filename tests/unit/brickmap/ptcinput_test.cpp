// Point clouds read from .ptc files (brickmap/ptcinput.h) with one channel of
// every type round-trip through a build and a .bkm file: each channel keeps
// its name, type, offset and values.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "brickmap/brickmap.h"
#include "brickmap/ptcinput.h"
#include "ptc/ptcfile.h"

namespace shl {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("shl_ptcinput_test_" + std::to_string(getpid()) + "_" + name))
      .string();
}

// Component k of any channel at p: smooth, different for every component.
float Field(const Vec3& p, int k) { return 0.5f + 0.3f * std::sin(2.f * p.x + 0.7f * float(k)) - 0.2f * p.z * float(k % 3); }

TEST(PtcInput, EveryChannelTypeRoundTripsThroughAMap) {
  const PtcType types[] = {PtcType::Float, PtcType::Color, PtcType::Point, PtcType::Vector, PtcType::Normal,
                           PtcType::Matrix};
  const char* names[] = {"occ", "Cs", "Pref", "dir", "Nref", "xform"};
  const int sizes[] = {1, 3, 3, 3, 3, 16};
  PtcCloud cloud;
  for (int t = 0; t < 6; ++t) ASSERT_TRUE(cloud.header.AddVariable(types[t], names[t]).ok());
  cloud.channels.resize(6);
  std::mt19937 rng(11);
  std::normal_distribution<float> g;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 n = glm::normalize(Vec3(g(rng), g(rng), g(rng)));
    const Vec3 p = 0.5f + 0.4f * n;
    cloud.positions.push_back(p);
    cloud.normals.push_back(n);
    cloud.radii.push_back(0.006f);
    for (int t = 0, k = 0; t < 6; ++t)
      for (int j = 0; j < sizes[t]; ++j, ++k) cloud.channels[t].push_back(Field(p, k));
  }
  const std::string ptc = TempPath("all.ptc"), bkm = TempPath("all.bkm");
  ASSERT_TRUE(SavePtc(ptc, cloud).ok());

  auto points = LoadPointSet(ptc);
  ASSERT_TRUE(points) << points.message();
  EXPECT_EQ(points->name, ptc);
  ASSERT_EQ(points->channels.size(), 6u);
  const ChannelType expected[] = {ChannelType::Float,  ChannelType::Color,  ChannelType::Point,
                                  ChannelType::Vector, ChannelType::Normal, ChannelType::Matrix};
  for (int t = 0; t < 6; ++t) {
    EXPECT_EQ(points->channels[t].name, names[t]);
    EXPECT_EQ(points->channels[t].type, expected[t]);
  }
  ASSERT_EQ(points->Stride(), 29);
  ASSERT_EQ(points->Size(), 20000u);
  for (size_t i = 0; i < points->Size(); i += 997) {
    EXPECT_EQ(points->positions[i], cloud.positions[i]);
    EXPECT_NEAR(glm::length(points->normals[i] - cloud.normals[i]), 0.f, 1e-3f);  // packed normals
    EXPECT_EQ(points->radii[i], 0.006f);
    for (int k = 0; k < 29; ++k) EXPECT_EQ(points->data[i * 29 + k], Field(cloud.positions[i], k));
  }

  auto built = BuildBrickMap(std::span<const PointSet>(&*points, 1), {});
  ASSERT_TRUE(built) << built.message();
  ASSERT_TRUE(WriteBrickMap(bkm, *built).ok());
  auto map = BrickMap::Open(bkm, {.cacheMB = 0.05});
  ASSERT_TRUE(map) << map.message();
  const BrickMapInfo& info = (*map)->Info();
  const int offsets[] = {0, 1, 4, 7, 10, 13};
  for (int t = 0; t < 6; ++t) {
    EXPECT_EQ(info.channels[t].name, names[t]);
    EXPECT_EQ(info.channels[t].type, expected[t]);
    EXPECT_EQ(info.ChannelOffset(names[t]), offsets[t]);
  }
  // At the input points, with their own radius, every component comes back
  // close to the field (the map is a box-filtered, pruned version of it).
  double worst = 0;
  for (size_t i = 0; i < points->Size(); i += 101) {
    float v[29];
    ASSERT_TRUE((*map)->Lookup(points->positions[i], points->normals[i], 0.006f, true, v));
    for (int k = 0; k < 29; ++k) worst = std::max(worst, double(std::abs(v[k] - Field(points->positions[i], k))));
  }
  EXPECT_LT(worst, 0.02);
  std::filesystem::remove(ptc);
  std::filesystem::remove(bkm);
}

TEST(PtcInput, DamagedCloudNamesFileAndPosition) {
  PtcCloud cloud;
  ASSERT_TRUE(cloud.header.AddVariable(PtcType::Color, "Cs").ok());
  cloud.channels.resize(1);
  for (int i = 0; i < 10; ++i) {
    cloud.positions.push_back(Vec3(float(i)));
    cloud.normals.push_back(Vec3(0, 0, 1));
    cloud.radii.push_back(0.1f);
    cloud.channels[0].insert(cloud.channels[0].end(), {1.f, 2.f, 3.f});
  }
  const std::string ptc = TempPath("cut.ptc");
  ASSERT_TRUE(SavePtc(ptc, cloud).ok());
  std::filesystem::resize_file(ptc, std::filesystem::file_size(ptc) - 5);
  auto points = LoadPointSet(ptc);
  ASSERT_FALSE(points);
  EXPECT_EQ(points.message().rfind(ptc + ": byte ", 0), 0u) << points.message();
  EXPECT_NE(points.message().find("truncated"), std::string::npos) << points.message();
  std::filesystem::remove(ptc);
}

}  // namespace
}  // namespace shl
