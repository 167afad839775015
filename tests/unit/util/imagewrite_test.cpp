// The TIFF and PNG writers of our own against OpenImageIO's: every sample
// type, channel count and naming that WriteImage accepts writes a file that
// OpenImageIO reads back with the same pixels and header as the file its own
// writer makes for the same request.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "util/imagemodule.h"
#include "util/imageio.h"
#include "util/random.h"
#include "util/texture.h"
#include "util/tiffwrite.h"

namespace shl {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("shl_imagewrite_" + std::to_string(getpid()) + "_" + name)).string();
}

// Values across and beyond [0, 1] (clamped by integer formats), with exact
// quantization steps k/255 and k/65535 as a renderer's Quantize makes them,
// and alpha 0 and 1 among them.
Image TestImage(int w, int h, int channels, uint64_t seed) {
  Image img(w, h, channels);
  SplitMix64 rng{seed};
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    switch (i % 5) {
      case 0: img.pixels[i] = 1.2f * rng.UniformFloat() - 0.1f; break;
      case 1: img.pixels[i] = float(int(rng.UniformFloat() * 256)) / 255; break;
      case 2: img.pixels[i] = float(int(rng.UniformFloat() * 65536)) / 65535; break;
      case 3: img.pixels[i] = rng.UniformFloat() < 0.3f ? 0.f : 1.f; break;
      default: img.pixels[i] = rng.UniformFloat(); break;
    }
  }
  return img;
}

struct Case {
  std::string ext;
  int channels;
  int integerBits;
  bool srgb;
  std::vector<std::string> names;
};

std::string Describe(const Case& c) {
  std::string s = c.ext + " " + std::to_string(c.channels) + " channels, integerBits " +
                  std::to_string(c.integerBits) + (c.srgb ? ", sRGB" : "") + ", names";
  for (const std::string& n : c.names) s += " " + n;
  return s;
}

void ExpectSameAsOpenImageIO(const Case& c, uint64_t seed) {
  SCOPED_TRACE(Describe(c));
  const Image img = TestImage(37, 29, c.channels, seed);
  WriteOptions o;
  o.integerBits = c.integerBits;
  o.srgbEncode = c.srgb;
  o.channelNames = c.names;
  const std::string ours = TempPath("ours" + c.ext), theirs = TempPath("theirs" + c.ext);
  const Status written = WriteImage(ours, img, o);
  ASSERT_TRUE(written.ok()) << written.message();
  ASSERT_TRUE(WriteImageWithOpenImageIO(theirs, img, o).ok());
  auto a = ReadImage(ours);
  auto b = ReadImage(theirs);
  ASSERT_TRUE(a) << a.message();
  ASSERT_TRUE(b) << b.message();
  ASSERT_EQ(a->width, b->width);
  ASSERT_EQ(a->height, b->height);
  ASSERT_EQ(a->channels, b->channels);
  size_t differing = 0, first = 0;
  for (size_t i = 0; i < a->pixels.size(); ++i)
    if (a->pixels[i] != b->pixels[i] && differing++ == 0) first = i;
  EXPECT_EQ(differing, 0u) << "first at sample " << first << ": " << a->pixels[first] << " vs " << b->pixels[first];
  auto ia = ReadImageInfo(ours);
  auto ib = ReadImageInfo(theirs);
  ASSERT_TRUE(ia && ib);
  EXPECT_EQ(ia->bitsPerSample, ib->bitsPerSample);
  EXPECT_EQ(ia->floatingPoint, ib->floatingPoint);
  EXPECT_EQ(ia->channelNames, ib->channelNames);
  fs::remove(ours);
  fs::remove(theirs);
}

// First: the writes of our own formats must not need OpenImageIO at all.
TEST(ImageWrite, OurFormatsDoNotLoadOpenImageIO) {
  ASSERT_FALSE(ImageModuleLoaded());
  const Image img = TestImage(8, 4, 4, 1);
  WriteOptions eight;
  eight.integerBits = 8;
  EXPECT_TRUE(WriteImage(TempPath("a.tif"), img, eight).ok());
  EXPECT_TRUE(WriteImage(TempPath("a.png"), img).ok());
  EXPECT_TRUE(WriteImage(TempPath("a.exr"), img).ok());
  DepthMap map;
  map.depth = TestImage(8, 4, 1, 2);
  EXPECT_TRUE(WriteDepthMap(TempPath("a.z"), map).ok());
  EXPECT_FALSE(ImageModuleLoaded());
  for (const char* n : {"a.tif", "a.png", "a.exr", "a.z"}) fs::remove(TempPath(n));
}

TEST(ImageWrite, TiffReadsBackAsOpenImageIOsTiff) {
  uint64_t seed = 10;
  for (int bits : {0, 8, 16})
    for (int channels = 1; channels <= 6; ++channels) {
      ExpectSameAsOpenImageIO({".tif", channels, bits, false, {}}, ++seed);
      ExpectSameAsOpenImageIO({".tiff", channels, bits, true, {}}, ++seed);
    }
  // A renderer's display names: alpha elsewhere than fourth, a depth channel, an AOV.
  ExpectSameAsOpenImageIO({".tif", 2, 8, false, {"R", "A"}}, ++seed);
  ExpectSameAsOpenImageIO({".tif", 5, 0, false, {"R", "G", "B", "A", "Z"}}, ++seed);
  ExpectSameAsOpenImageIO({".tif", 5, 16, false, {"R", "G", "B", "A", "_occlusion.R"}}, ++seed);
  ExpectSameAsOpenImageIO({".tif", 4, 8, false, {"R", "G", "B", "_occlusion.R"}}, ++seed);
  ExpectSameAsOpenImageIO({".tif", 1, 0, false, {"Z"}}, ++seed);
}

TEST(ImageWrite, PngReadsBackAsOpenImageIOsPng) {
  uint64_t seed = 100;
  for (int bits : {0, 8, 16})
    for (int channels = 1; channels <= 4; ++channels)
      for (bool srgb : {false, true}) ExpectSameAsOpenImageIO({".png", channels, bits, srgb, {}}, ++seed);
  // Colour divided by an alpha that is not the fourth channel, or by none.
  ExpectSameAsOpenImageIO({".png", 2, 8, false, {"Y", "A"}}, ++seed);
  ExpectSameAsOpenImageIO({".png", 4, 16, false, {"R", "G", "B", "Z"}}, ++seed);
  ExpectSameAsOpenImageIO({".png", 3, 8, false, {"R", "A", "B"}}, ++seed);
}

// Through the OpenEXR module: half, or float when asked or when a value is
// beyond half's range, under the display's channel names.
TEST(ImageWrite, ExrReadsBackAsOpenImageIOsExr) {
  uint64_t seed = 200;
  for (int channels = 1; channels <= 6; ++channels) ExpectSameAsOpenImageIO({".exr", channels, 0, false, {}}, ++seed);
  ExpectSameAsOpenImageIO({".exr", 5, 0, false, {"R", "G", "B", "A", "Z"}}, ++seed);
  ExpectSameAsOpenImageIO({".exr", 4, 0, false, {"_occlusion.R", "_occlusion.G", "_occlusion.B", "A"}}, ++seed);
  ExpectSameAsOpenImageIO({".exr", 1, 0, false, {"Z"}}, ++seed);
}

TEST(ImageWrite, ExrIsFloatWhenAskedOrBeyondHalf) {
  Image img = TestImage(9, 7, 3, 5);
  const std::string path = TempPath("range.exr");
  for (int variant = 0; variant < 3; ++variant) {
    SCOPED_TRACE(variant);
    WriteOptions o;
    o.fullFloat = variant == 1;
    if (variant == 2) img.pixels[4] = 1e6f;  // a sun: inf as half
    ASSERT_TRUE(WriteImage(path, img, o).ok());
    auto info = ReadImageInfo(path);
    ASSERT_TRUE(info);
    EXPECT_EQ(info->bitsPerSample, variant == 0 ? 16 : 32);
    EXPECT_TRUE(info->floatingPoint);
    auto back = ReadImage(path);
    ASSERT_TRUE(back);
    for (size_t i = 0; i < img.pixels.size(); ++i) {
      // Half keeps 11 significant bits.
      const float tolerance = variant == 0 ? std::abs(img.pixels[i]) / 1024 : 0.f;
      ASSERT_NEAR(back->pixels[i], img.pixels[i], tolerance) << "sample " << i;
    }
  }
  fs::remove(path);
}

TEST(ImageWrite, DepthMapReadsBackWithItsMatrices) {
  DepthMap map;
  map.depth = TestImage(21, 13, 1, 7);
  map.depth.pixels[5] = 1e30f;  // the far background of a shadow pass
  for (int i = 0; i < 16; ++i) map.worldToCamera[size_t(i)] = float(i) * 0.5f - 3, map.worldToScreen[size_t(i)] = 1.f / float(i + 1);
  const std::string ours = TempPath("ours.z"), theirs = TempPath("theirs.z");
  ASSERT_TRUE(WriteDepthMap(ours, map).ok());
  ASSERT_TRUE(WriteDepthMapWithOpenImageIO(theirs, map).ok());
  for (const std::string& path : {ours, theirs}) {
    auto back = ReadDepthMap(path);
    ASSERT_TRUE(back) << back.message();
    EXPECT_EQ(back->depth.pixels, map.depth.pixels);
    EXPECT_EQ(back->worldToCamera, map.worldToCamera);
    EXPECT_EQ(back->worldToScreen, map.worldToScreen);
    fs::remove(path);
  }
}

// Uncompressed strips: the layout is exact (8-byte header, one directory,
// its out-of-line values, then width*height*channels samples), and the
// samples are the values rounded to the nearest step.
TEST(ImageWrite, UncompressedTiffHoldsTheRoundedSamples) {
  const Image img = TestImage(300, 250, 3, 3);  // several strips
  TiffWriteOptions o;
  o.type = SampleType::UInt16;
  o.deflate = false;
  auto bytes = EncodeTiff(img, o);
  ASSERT_TRUE(bytes) << bytes.message();
  const size_t samples = img.pixels.size() * 2;
  ASSERT_GT(bytes->size(), samples);
  EXPECT_LT(bytes->size(), samples + 512);
  const std::string path = TempPath("raw.tif");
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes->data()), std::streamsize(bytes->size()));
  auto back = ReadImage(path);
  ASSERT_TRUE(back) << back.message();
  ASSERT_EQ(back->pixels.size(), img.pixels.size());
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    const float want = std::round(std::clamp(img.pixels[i], 0.f, 1.f) * 65535) / 65535;
    ASSERT_NEAR(back->pixels[i], want, 1e-7f) << "sample " << i;
  }
  fs::remove(path);
}

TEST(ImageWrite, RefusesWhatItCannotStore) {
  Image img = TestImage(4, 4, 3, 9);
  img.pixels[7] = std::nanf("");
  const std::string path = TempPath("nan.tif");
  Status s = WriteImage(path, img);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), path + ": pixel (2, 0) is nan, which is not finite; nothing written");
  EXPECT_FALSE(fs::exists(path));
  WriteOptions bits;
  bits.integerBits = 12;
  EXPECT_EQ(WriteImage(TempPath("x.png"), TestImage(2, 2, 3, 1), bits).message(),
            TempPath("x.png") + ": 12-bit integer samples are not supported (8 or 16)");
}

}  // namespace
}  // namespace shl
