// shfarm's planning arithmetic: strips of equal cost, the makespan of an
// array on N slots, and the strip merge against the whole image.
#include "tools/shfarm/farmplan.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <numeric>

#include "util/imageio.h"

namespace shl::farm {
namespace {

TEST(BalancedRows, UniformCostCutsEqualHeights) {
  EXPECT_EQ(BalancedRows(std::vector<double>(12, 1.0), 4), (std::vector<int>{0, 3, 6, 9, 12}));
  EXPECT_EQ(BalancedRows(std::vector<double>(10, 0.0), 3), (std::vector<int>{0, 3, 6, 10}));
}

TEST(BalancedRows, HeavyRowsGetThinStrips) {
  // Rows 0..7 cost 1, rows 8 and 9 cost 7: half the total is 11, passed in
  // the middle of row 8 (at 11.5), so the cut is before it: 8 | 14 (cutting
  // after it would give 15 | 7).
  std::vector<double> cost(10, 1.0);
  cost[8] = cost[9] = 7;
  EXPECT_EQ(BalancedRows(cost, 2), (std::vector<int>{0, 8, 10}));
  // One heavy row in the middle of 9: three strips, the heavy one alone.
  std::vector<double> mid(9, 1.0);
  mid[4] = 10;
  const auto b = BalancedRows(mid, 3);
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(b[1], 4);
  EXPECT_EQ(b[2], 5);
}

TEST(BalancedRows, NeverAnEmptyStrip) {
  std::vector<double> cost(5, 0.0);
  cost[0] = 100;
  const auto b = BalancedRows(cost, 5);
  EXPECT_EQ(b, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(BalancedRows(cost, 50).size(), 6u);  // at most one strip per row
}

TEST(Makespan, InOrderDispatch) {
  EXPECT_DOUBLE_EQ(Makespan({}, 4), 0);
  EXPECT_DOUBLE_EQ(Makespan({1, 1, 1, 1}, 2), 2);
  EXPECT_DOUBLE_EQ(Makespan({1, 1, 1, 1}, 2, 0.5), 3);
  // The straggler: the heavy task last finishes alone.
  EXPECT_DOUBLE_EQ(Makespan({1, 1, 1, 1, 4}, 4), 5);
  EXPECT_DOUBLE_EQ(Makespan({4, 1, 1, 1, 1}, 4), 4);
  EXPECT_DOUBLE_EQ(Makespan({3, 5}, 8), 5);
}

TEST(RowCost, StripsSpreadEvenly) {
  auto rows = RowCostFromStrips({0, 2, 6}, {4, 2});
  ASSERT_TRUE(rows);
  EXPECT_EQ(*rows, (std::vector<double>{2, 2, 0.5, 0.5, 0.5, 0.5}));
  EXPECT_EQ(StripCosts(*rows, {0, 3, 6}), (std::vector<double>{4.5, 1.5}));
  EXPECT_FALSE(RowCostFromStrips({0, 2, 6}, {4}));
  EXPECT_FALSE(RowCostFromStrips({0, 2, 2}, {4, 1}));
}

TEST(MergeStrips, StackedStripsEqualTheWholeImage) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("shl_farmplan_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const char* ext : {".exr", ".tif"}) {
    Image whole(7, 9, 4);
    for (size_t i = 0; i < whole.pixels.size(); ++i) whole.pixels[i] = float(i % 251) / 250.f;
    WriteOptions wo;
    wo.srgbEncode = false;
    wo.integerBits = std::string(ext) == ".tif" ? 16 : 0;
    wo.channelNames = {"R", "G", "B", "A"};
    const std::vector<int> bounds{0, 2, 3, 9};
    std::vector<std::string> parts;
    for (size_t k = 0; k + 1 < bounds.size(); ++k) {
      Image strip(7, bounds[k + 1] - bounds[k], 4);
      std::copy(whole.At(0, bounds[k]), whole.At(0, bounds[k]) + strip.pixels.size(), strip.pixels.begin());
      parts.push_back((dir / ("part" + std::to_string(k) + ext)).string());
      ASSERT_TRUE(WriteImage(parts.back(), strip, wo).ok());
    }
    const std::string reference = (dir / (std::string("whole") + ext)).string();
    const std::string merged = (dir / (std::string("merged") + ext)).string();
    ASSERT_TRUE(WriteImage(reference, whole, wo).ok());
    ASSERT_TRUE(MergeStrips(parts, bounds, merged).ok());
    auto a = ReadImage(reference), b = ReadImage(merged);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->pixels, b->pixels) << ext;
    auto info = ReadImageInfo(merged);
    ASSERT_TRUE(info);
    EXPECT_EQ(info->bitsPerSample, 16);  // 16-bit TIFF integers, half EXR
    // A strip of the wrong height is refused, naming it, before writing.
    const Status bad = MergeStrips(parts, {0, 2, 4, 9}, (dir / "bad.exr").string());
    EXPECT_FALSE(bad.ok());
    EXPECT_NE(bad.message().find("part1"), std::string::npos) << bad.message();
    EXPECT_FALSE(fs::exists(dir / "bad.exr"));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shl::farm
