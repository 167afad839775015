// The .bkm writer and reader at the edges of the format: limits the writer
// must respect so that every file it writes can be read back, and header /
// channel-table fields a reader must check (docs/brickmap.md, "What a reader
// checks").
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "brickmap/brickmap.h"
#include "brickmap/format.h"

namespace shl {
namespace {

PointSet OnePoint(std::vector<Channel> channels) {
  PointSet s;
  s.name = "wide.ptc";
  s.channels = std::move(channels);
  s.positions = {Vec3(0.5f)};
  s.normals = {Vec3(0, 0, 1)};
  s.radii = {0.1f};
  s.data.assign(s.Stride(), 1.f);
  return s;
}

std::vector<Channel> Channels(int count, ChannelType type) {
  std::vector<Channel> c(count);
  for (int i = 0; i < count; ++i) c[i] = {std::to_string(i), type};
  return c;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("shl_bkmfile_test_" + std::to_string(getpid()) + "_" + name))
      .string();
}

TEST(BkmLimits, BuildRejectsMoreFloatsThanTheFormatHolds) {
  // 1025 matrices = 16400 floats per voxel, more than kMaxStride (16384).
  const PointSet s = OnePoint(Channels(1025, ChannelType::Matrix));
  auto map = BuildBrickMap(std::span<const PointSet>(&s, 1), {});
  ASSERT_FALSE(map);
  EXPECT_EQ(map.message(),
            "wide.ptc: 1025 channels of 16400 floats are more than a brick map holds (4096 channels, 16384 floats)");
  // The largest map the format holds builds, writes and reads back.
  const PointSet ok = OnePoint(Channels(1024, ChannelType::Matrix));
  auto built = BuildBrickMap(std::span<const PointSet>(&ok, 1), {});
  ASSERT_TRUE(built) << built.message();
  const std::string path = TempPath("widest.bkm");
  ASSERT_TRUE(WriteBrickMap(path, *built).ok());
  auto read = BrickMap::Open(path, {.loadAll = true});
  ASSERT_TRUE(read) << read.message();
  EXPECT_EQ((*read)->Info().stride, 16384);
  std::filesystem::remove(path);
}

TEST(BkmLimits, WriterRefusesWhatReadersReject) {
  const PointSet s = OnePoint(Channels(4096, ChannelType::Float));
  auto built = BuildBrickMap(std::span<const PointSet>(&s, 1), {});
  ASSERT_TRUE(built) << built.message();
  // A map assembled in memory with one channel more than a file may hold.
  built->info.channels = Channels(4097, ChannelType::Float);
  const std::string path = TempPath("toomany.bkm");
  const Status st = WriteBrickMap(path, *built);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.message(), path + ": too many channels for a brick map (4097 channels, 4096 floats per voxel)");
  EXPECT_FALSE(std::filesystem::exists(path));
}

// A small valid file whose header and channel table the tests then edit,
// fixing the checksums so that the structural checks behind them answer.
class BkmHeader : public ::testing::Test {
 protected:
  void SetUp() override {
    PointSet s = OnePoint({{"abcdefghij", ChannelType::Float}});  // entry 14 bytes + 2 padding
    auto built = BuildBrickMap(std::span<const PointSet>(&s, 1), {});
    ASSERT_TRUE(built) << built.message();
    const std::string path = TempPath("header.bkm");
    ASSERT_TRUE(WriteBrickMap(path, *built).ok());
    std::ifstream in(path, std::ios::binary);
    bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    std::filesystem::remove(path);
    ASSERT_GT(bytes_.size(), 200u);
    ASSERT_EQ(Error(bytes_), "");
  }
  template <typename T>
  void Set(size_t offset, T v) {
    std::memcpy(&bytes_[offset], &v, sizeof v);
  }
  static std::string Error(std::vector<uint8_t> b) {
    uint64_t dataOffset;
    std::memcpy(&dataOffset, &b[104], 8);
    const uint32_t meta = bkm::Crc32(&b[128], dataOffset - 128);
    std::memcpy(&b[120], &meta, 4);
    const uint32_t head = bkm::Crc32(b.data(), 124);
    std::memcpy(&b[124], &head, 4);
    auto m = BrickMap::OpenMemory(std::move(b), "x.bkm", {.loadAll = true});
    return m ? std::string() : m.message();
  }
  std::vector<uint8_t> bytes_;
};

TEST_F(BkmHeader, ChannelTableMustEndWhereTheTocStarts) {
  Set<uint16_t>(130, 2);  // name "ab": the entry ends at 134, padding to 136, TOC at 144
  EXPECT_EQ(Error(bytes_), "x.bkm: byte 134: the channel table ends here but the table of contents starts at byte 144");
}

TEST_F(BkmHeader, PaddingMustBeZero) {
  bytes_[143] = 1;
  EXPECT_EQ(Error(bytes_), "x.bkm: byte 143: padding after the channel table is not zero");
}

TEST_F(BkmHeader, BuildParametersMustBeSane) {
  auto b = bytes_;
  std::memcpy(&b[36], &(const float&)std::numeric_limits<float>::quiet_NaN(), 4);
  EXPECT_EQ(Error(b), "x.bkm: byte 36: bad maxerror");
  b = bytes_;
  const float zero = 0.f;
  std::memcpy(&b[40], &zero, 4);
  EXPECT_EQ(Error(b), "x.bkm: byte 40: bad radiusscale");
  b = bytes_;
  b[45] = 1;
  EXPECT_EQ(Error(b), "x.bkm: byte 44: reserved field is not zero");
}

}  // namespace
}  // namespace shl
