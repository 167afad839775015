// The image reader against hostile headers and short files, and the writer
// against values a format cannot hold.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "util/imageio.h"

namespace shl {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("shl_imageio_" + std::to_string(getpid()) + "_" + name)).string();
}

std::string WriteBytes(const std::string& name, const std::string& bytes) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string Floats(size_t n, float v) {
  std::vector<float> f(n, v);
  return std::string(reinterpret_cast<const char*>(f.data()), n * sizeof(float));
}

TEST(ImageRead, HugePfmHeaderIsRefusedBeforeAllocating) {
  const std::string path = WriteBytes("huge.pfm", "PF\n2000000000 1000000000\n-1.0\n");
  auto img = ReadImage(path);
  ASSERT_FALSE(img);
  EXPECT_EQ(img.message(), path + ": 2000000000 x 1000000000 x 3 channels is too large (it would need 2.4e+10 GB;"
                                  " the limit is 2^31 pixels)");
  fs::remove(path);
}

// What ReadImage says of an RGB file declaring 200000 x 100000 pixels.
std::string TooLarge200000x100000(const std::string& path) {
  return path + ": 200000 x 100000 x 3 channels is too large (it would need 240 GB; the limit is 2^31 pixels)";
}

TEST(ImageRead, HugeHdrHeaderIsRefusedWithTheBytesItWouldNeed) {
  const std::string path = WriteBytes("huge.hdr", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 200000\n");
  auto img = ReadImage(path);
  ASSERT_FALSE(img);
  EXPECT_EQ(img.message(), TooLarge200000x100000(path));
  fs::remove(path);
}

// A real EXR whose header is patched to a 200000 x 100000 data window, with
// room for its line-offset table so OpenEXR opens it.
TEST(ImageRead, HugeExrDataWindowIsRefused) {
  const std::string path = TempPath("huge.exr");
  ASSERT_TRUE(WriteImage(path, Image(8, 4, 3, 1.f)).ok());
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    bytes = ss.str();
  }
  for (const std::string attribute : {"dataWindow", "displayWindow"}) {
    const std::string key = attribute + std::string("\0box2i\0", 7);
    const size_t at = bytes.find(key);
    ASSERT_NE(at, std::string::npos) << attribute;
    const int32_t box[4] = {0, 0, 199999, 99999};  // xmin, ymin, xmax, ymax (little endian)
    std::memcpy(&bytes[at + key.size() + 4], box, sizeof box);
  }
  bytes.append(800000, '\0');
  std::ofstream(path, std::ios::binary) << bytes;
  auto img = ReadImage(path);
  ASSERT_FALSE(img);
  EXPECT_EQ(img.message(), TooLarge200000x100000(path));
  fs::remove(path);
}

TEST(ImageRead, TruncatedPfmSaysHowManyBytesAreMissing) {
  const std::string header = "PF\n8 4\n-1.0\n";
  const std::string full = WriteBytes("full.pfm", header + Floats(8 * 4 * 3, 0.5f));
  auto ok = ReadImage(full);
  ASSERT_TRUE(ok) << ok.message();
  EXPECT_EQ(ok->pixels[17], 0.5f);
  const std::string cut = WriteBytes("cut.pfm", header + Floats(8 * 4 * 3 - 5, 0.5f));
  auto img = ReadImage(cut);
  ASSERT_FALSE(img);
  EXPECT_EQ(img.message(), cut + ": truncated: expected 384 bytes of pixels, got 364");
  // A grey PFM with CR LF and extra spaces in its header.
  const std::string grey = WriteBytes("grey.pfm", "Pf\r\n4    2\n-1.0\n" + Floats(7, 1.f));
  auto g = ReadImage(grey);
  ASSERT_FALSE(g);
  EXPECT_EQ(g.message(), grey + ": truncated: expected 32 bytes of pixels, got 28");
  for (const std::string& p : {full, cut, grey}) fs::remove(p);
}

TEST(ImageWrite, RefusesNonFinitePixelsNamingTheFirst) {
  Image img(5, 3, 3, 1.f);
  img.At(2, 1)[1] = NAN;
  img.At(4, 2)[0] = INFINITY;
  for (const char* ext : {".exr", ".png", ".tif"}) {
    const std::string path = TempPath(std::string("nan") + ext);
    fs::remove(path);
    const Status s = WriteImage(path, img);
    ASSERT_FALSE(s.ok()) << ext;
    EXPECT_EQ(s.message(), path + ": pixel (2, 1) is nan, which is not finite; nothing written");
    EXPECT_FALSE(fs::exists(path));
  }
}

// Half overflows to inf above 65504; such an EXR is written as float. RGBE
// wraps from 2^127 on (3e38 came back as 0), so .hdr refuses those.
TEST(ImageWrite, KeepsValuesBeyondHalfAndRefusesWhatRgbeCannotHold) {
  Image img(4, 2, 3, 2.f);
  img.At(1, 1)[2] = 1e5f;
  const std::string exr = TempPath("sun.exr");
  ASSERT_TRUE(WriteImage(exr, img).ok());
  auto back = ReadImage(exr);
  ASSERT_TRUE(back) << back.message();
  EXPECT_EQ(back->At(1, 1)[2], 1e5f);
  EXPECT_EQ(back->At(0, 0)[0], 2.f);
  img.At(3, 0)[0] = 3e38f;
  const std::string hdr = TempPath("sun.hdr");
  fs::remove(hdr);
  const Status s = WriteImage(hdr, img);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), hdr + ": pixel (3, 0) is 3e+38, which an .hdr file cannot hold; nothing written");
  EXPECT_FALSE(fs::exists(hdr));
  img.At(3, 0)[0] = 1e30f;
  ASSERT_TRUE(WriteImage(hdr, img).ok());
  auto rgbe = ReadImage(hdr);
  ASSERT_TRUE(rgbe) << rgbe.message();
  EXPECT_NEAR(rgbe->At(3, 0)[0], 1e30f, 1e28f);
  fs::remove(exr);
  fs::remove(hdr);
}

}  // namespace
}  // namespace shl
