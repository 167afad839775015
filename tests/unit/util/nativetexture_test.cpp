// Textures read and filtered without OpenImageIO (util/nativetexture.h):
// the PPM/PGM decoder, lookups against OpenImageIO's TextureSystem on the
// same pixels stored as a TIFF, wrap modes, MIP filtering of a checker, and
// that opening and looking one up never loads the image module.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/unit/scratch.h"
#include "util/imagemodule.h"
#include "util/imageio.h"
#include "util/nativetexture.h"
#include "util/texture.h"

namespace shl {
namespace {

std::string Dir() { return test::ProcessScratchDir("shl_nativetexture"); }

// A w x h PPM (P6, 8 bits) or PGM (P5) of the image's values times 255.
std::string WritePnm(const std::string& name, const Image& img) {
  const std::string path = Dir() + "/" + name;
  std::ofstream out(path, std::ios::binary);
  out << (img.channels == 3 ? "P6" : "P5") << "\n# a comment\n" << img.width << " " << img.height << "\n255\n";
  for (float v : img.pixels) out.put(char(static_cast<unsigned char>(std::lround(v * 255))));
  return path;
}

// Values on the 8-bit grid, so the PPM and a float TIFF hold the same.
Image Pattern(int w, int h) {
  Image img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < 3; ++k) img.At(x, y)[k] = float((x * 37 + y * 91 + k * 53) % 256) / 255.f;
  return img;
}

Image Checker(int n, int square) {
  Image img(n, n, 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      for (int k = 0; k < 3; ++k) img.At(x, y)[k] = ((x / square + y / square) % 2) ? 1.f : 0.f;
  return img;
}

// First: nothing before it may have loaded the module in this process.
TEST(NativeTexture, OpenAndLookupDoNotLoadTheImageModule) {
  const std::string path = WritePnm("first.ppm", Checker(16, 4));
  auto tex = TextureFile::Open(path);
  ASSERT_TRUE(tex) << tex.message();
  EXPECT_EQ(tex->width(), 16);
  EXPECT_EQ(tex->height(), 16);
  EXPECT_EQ(tex->channels(), 3);
  float rgb[3];
  EXPECT_TRUE(tex->Lookup({}, 0.5f / 16, 0.5f / 16, 0, 0, 0, 0, 3, rgb));
  EXPECT_FALSE(ImageModuleLoaded());
}

TEST(NativeTexture, DecodesPpmAndSixteenBitPgm) {
  int channels = 0;
  auto l = detail::DecodePnm(std::string("P6 2 1 255\n") + char(0) + char(51) + char(255) + char(255) + char(0) +
                                 char(102),
                             "a.ppm", channels);
  ASSERT_TRUE(l) << l.message();
  EXPECT_EQ(channels, 3);
  ASSERT_EQ(l->texels.size(), 6u);
  EXPECT_FLOAT_EQ(l->texels[1], 0.2f);
  EXPECT_FLOAT_EQ(l->texels[5], 0.4f);
  auto g = detail::DecodePnm(std::string("P5\n1 1\n65535\n") + char(0x80) + char(0x00), "b.pgm", channels);
  ASSERT_TRUE(g) << g.message();
  EXPECT_EQ(channels, 1);
  EXPECT_NEAR(g->texels[0], 32768.f / 65535.f, 1e-7f);
  auto shortFile = detail::DecodePnm("P6 2 2 255\nabc", "c.ppm", channels);
  ASSERT_FALSE(shortFile);
  EXPECT_NE(shortFile.message().find("c.ppm: PPM/PGM file is short by 9 bytes"), std::string::npos)
      << shortFile.message();
  EXPECT_FALSE(detail::DecodePnm("P6 2 x 255\n", "d.ppm", channels));
}

// Magnified lookups at the finest level (the B-spline of "smart" and
// "bicubic", bilinear, closest) give what OpenImageIO gives on the same
// pixels, at texel centres and between them, under every wrap mode.
TEST(NativeTexture, MatchesOpenImageIOWhenMagnifying) {
  const Image img = Pattern(16, 8);
  const std::string ppm = WritePnm("pattern.ppm", img);
  // An EXR: OpenImageIO's TextureSystem reads it (a TIFF would be native too).
  const std::string tif = Dir() + "/pattern.exr";
  WriteOptions full;
  full.fullFloat = true;
  ASSERT_TRUE(WriteImage(tif, img, full));
  ASSERT_EQ(*detail::OpenNativeTexture(tif), nullptr);
  auto native = TextureFile::Open(ppm);
  auto oiio = TextureFile::Open(tif);
  ASSERT_TRUE(native) << native.message();
  ASSERT_TRUE(oiio) << oiio.message();
  const TextureInterp interps[] = {TextureInterp::Smart, TextureInterp::Bilinear, TextureInterp::Bicubic,
                                   TextureInterp::Closest};
  const TextureWrap wraps[] = {TextureWrap::Default, TextureWrap::Black, TextureWrap::Clamp, TextureWrap::Periodic,
                               TextureWrap::Mirror};
  int compared = 0;
  for (TextureInterp interp : interps)
    for (TextureWrap wrap : wraps)
      for (float s = -0.3f; s < 1.3f; s += 0.071f)
        for (float t = -0.2f; t < 1.2f; t += 0.093f) {
          TextureLookupOptions o;
          o.interp = interp;
          o.swrap = o.twrap = wrap;
          float a[3], b[3];
          // A footprint of a fifth of a texel: magnified.
          const float d = 0.2f / 16;
          ASSERT_TRUE(native->Lookup(o, s, t, d, 0, 0, d / 2, 3, a));
          ASSERT_TRUE(oiio->Lookup(o, s, t, d, 0, 0, d / 2, 3, b));
          for (int k = 0; k < 3; ++k)
            ASSERT_NEAR(a[k], b[k], 2e-4f) << "interp " << int(interp) << " wrap " << int(wrap) << " s " << s
                                           << " t " << t << " channel " << k;
          ++compared;
        }
  EXPECT_GT(compared, 1000);
}

// Texel centres give the texel (the B-spline is exact on a constant
// block); a footprint the size of the image gives the image's mean through
// the MIP pyramid; periodic wrap repeats; black wrap is 0 outside.
TEST(NativeTexture, CheckerValuesMeanAndWrap) {
  const std::string path = WritePnm("checker.ppm", Checker(64, 8));
  auto tex = TextureFile::Open(path);
  ASSERT_TRUE(tex) << tex.message();
  float c[3];
  TextureLookupOptions o;
  // Texel (12, 4) sits in the middle of square (1, 0): white.
  tex->Lookup(o, 12.5f / 64, 4.5f / 64, 0, 0, 0, 0, 3, c);
  EXPECT_NEAR(c[0], 1.f, 1e-5f);
  tex->Lookup(o, 4.5f / 64, 4.5f / 64, 0, 0, 0, 0, 3, c);
  EXPECT_NEAR(c[0], 0.f, 1e-5f);
  // Isotropic and 8:1 anisotropic footprints covering many squares.
  tex->Lookup(o, 0.5f, 0.5f, 1.f, 0, 0, 1.f, 3, c);
  EXPECT_NEAR(c[0], 0.5f, 0.02f);
  tex->Lookup(o, 0.5f, 0.5f, 0.5f, 0, 0, 0.5f / 8, 3, c);
  EXPECT_NEAR(c[0], 0.5f, 0.1f);
  // blur over the whole image (clamped: black wrap would blend in the
  // black around it).
  o.sblur = o.tblur = 1;
  o.swrap = o.twrap = TextureWrap::Clamp;
  tex->Lookup(o, 0.3f, 0.6f, 0, 0, 0, 0, 3, c);
  EXPECT_NEAR(c[0], 0.5f, 0.05f);
  o = {};
  o.swrap = o.twrap = TextureWrap::Periodic;
  float d[3];
  tex->Lookup(o, 12.5f / 64 + 1, 4.5f / 64 - 2, 0, 0, 0, 0, 3, d);
  EXPECT_NEAR(d[0], 1.f, 1e-5f);
  o.swrap = o.twrap = TextureWrap::Black;
  tex->Lookup(o, 1.5f, 0.5f, 0, 0, 0, 0, 3, d);
  EXPECT_EQ(d[0], 0.f);
}

// Magnified lookups of a native file against OpenImageIO's of an EXR of
// the same pixels (one level each), at and between texel centres.
void ExpectMagnifiedLookupsMatch(const TextureFile& native, const TextureFile& oiio, TextureWrap wrap, float tol) {
  for (float s = -0.2f; s < 1.2f; s += 0.057f)
    for (float t = -0.2f; t < 1.2f; t += 0.083f) {
      TextureLookupOptions o;
      o.swrap = o.twrap = wrap;
      float a[3], b[3];
      const float d = 0.2f / float(native.width());
      ASSERT_TRUE(native.Lookup(o, s, t, d, 0, 0, d, 3, a));
      ASSERT_TRUE(oiio.Lookup(o, s, t, d, 0, 0, d, 3, b));
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(a[k], b[k], tol) << "s " << s << " t " << t << " channel " << k;
    }
}

// TIFFs of 8 bits (horizontal predictor), 16 bits and float, striped as
// util/tiffwrite.h writes them, are read natively with their values.
TEST(NativeTexture, PlainTiffsOfEverySampleType) {
  const Image img = Pattern(24, 12);
  const std::string exr = Dir() + "/plain.exr";
  WriteOptions full;
  full.fullFloat = true;
  ASSERT_TRUE(WriteImage(exr, img, full));
  auto oiio = TextureFile::Open(exr);
  ASSERT_TRUE(oiio) << oiio.message();
  for (int bits : {8, 16, 0}) {
    const std::string tif = Dir() + "/plain" + std::to_string(bits) + ".tif";
    WriteOptions o;
    o.integerBits = bits;
    o.srgbEncode = false;
    ASSERT_TRUE(WriteImage(tif, img, o));
    auto native = detail::OpenNativeTexture(tif);
    ASSERT_TRUE(native) << native.message();
    ASSERT_NE(*native, nullptr) << bits;
    ASSERT_EQ((*native)->channels, 3);
    ASSERT_EQ((*native)->levels[0].width, 24);
    for (size_t k = 0; k < img.pixels.size(); ++k)
      ASSERT_NEAR((*native)->levels[0].texels[k], img.pixels[k], bits == 8 ? 1e-6f : 1e-4f) << bits << " " << k;
    auto tex = TextureFile::Open(tif);
    ASSERT_TRUE(tex);
    ExpectMagnifiedLookupsMatch(*tex, *oiio, TextureWrap::Clamp, 2e-4f);
  }
}

// MakeTexture's tiled, MIP-mapped, deflated float TIFF is read natively
// with its levels and its wrap modes; magnified it looks up as OpenImageIO
// looks up the picture, minified close to OpenImageIO on its own MIP-mapped
// EXR of the same picture.
TEST(NativeTexture, MakeTextureFilesWithTheirLevelsAndWrap) {
  const Image img = Pattern(128, 64);
  const std::string tx = Dir() + "/made.tx", mipExr = Dir() + "/made.exr", exr = Dir() + "/picture.exr";
  ASSERT_TRUE(MakeTexture(img, tx, "periodic"));
  ASSERT_TRUE(MakeTexture(img, mipExr, "periodic"));
  WriteOptions full;
  full.fullFloat = true;
  ASSERT_TRUE(WriteImage(exr, img, full));
  auto native = detail::OpenNativeTexture(tx);
  ASSERT_TRUE(native) << native.message();
  ASSERT_NE(*native, nullptr);
  EXPECT_EQ((*native)->levels.size(), 8u);  // 128x64 .. 1x1
  EXPECT_EQ((*native)->swrap, TextureWrap::Periodic);
  EXPECT_EQ((*native)->twrap, TextureWrap::Periodic);
  auto tex = TextureFile::Open(tx), pic = TextureFile::Open(exr), mip = TextureFile::Open(mipExr);
  ASSERT_TRUE(tex && pic && mip);
  ExpectMagnifiedLookupsMatch(*tex, *pic, TextureWrap::Periodic, 2e-4f);
  // The file's periodic wrap is the default.
  float a[3], b[3];
  tex->Lookup({}, 0.3f + 1, 0.4f - 1, 0, 0, 0, 0, 3, a);
  tex->Lookup({}, 0.3f, 0.4f, 0, 0, 0, 0, 3, b);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], 1e-5f);
  // Minified 4, 16 and 64 times: the MIP levels (the pattern's mean is
  // about 0.5; the two filters weigh a footprint differently).
  for (float d : {4.f / 128, 16.f / 128, 64.f / 128}) {
    double sq = 0;
    int n = 0;
    for (float s = 0.05f; s < 1; s += 0.09f)
      for (float t = 0.05f; t < 1; t += 0.11f) {
        tex->Lookup({}, s, t, d, 0, 0, d, 3, a);
        mip->Lookup({}, s, t, d, 0, 0, d, 3, b);
        for (int k = 0; k < 3; ++k) sq += (a[k] - b[k]) * (a[k] - b[k]), ++n;
      }
    EXPECT_LT(std::sqrt(sq / n), 0.06) << "footprint " << d;
  }
}

// A TIFF cut short, or with its first directory pointing past the end, is
// declined (OpenImageIO then says what is wrong), never read out of bounds.
TEST(NativeTexture, DamagedTiffsAreLeftToOpenImageIO) {
  const std::string good = Dir() + "/good.tif";
  ASSERT_TRUE(WriteImage(good, Pattern(40, 30)));
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 100u);
  for (size_t keep : {size_t(8), size_t(64), bytes.size() / 2, bytes.size() - 1}) {
    const std::string cut = Dir() + "/cut" + std::to_string(keep) + ".tif";
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, keep);
    auto t = detail::OpenNativeTexture(cut);
    ASSERT_TRUE(t) << t.message();
    EXPECT_EQ(*t, nullptr) << keep;
  }
  std::string wild = bytes;
  wild[4] = wild[5] = wild[6] = char(0x7f);  // the first directory's offset
  const std::string wildPath = Dir() + "/wild.tif";
  std::ofstream(wildPath, std::ios::binary) << wild;
  auto t = detail::OpenNativeTexture(wildPath);
  ASSERT_TRUE(t);
  EXPECT_EQ(*t, nullptr);
}

// Channels past the file's get the fill value; a grey map fills every one.
TEST(NativeTexture, ChannelsFillAndGrey) {
  Image grey(4, 4, 1, 0.6f);
  auto g = TextureFile::Open(WritePnm("grey.pgm", grey));
  ASSERT_TRUE(g) << g.message();
  EXPECT_EQ(g->channels(), 1);
  float v[4];
  TextureLookupOptions o;
  o.fill = 0.25f;
  g->Lookup(o, 0.5f, 0.5f, 0, 0, 0, 0, 3, v);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(v[k], 0.6f, 1e-5f) << k;
  auto rgb = TextureFile::Open(WritePnm("rgb.ppm", Image(4, 4, 3, 0.2f)));
  ASSERT_TRUE(rgb);
  o.firstChannel = 2;
  rgb->Lookup(o, 0.5f, 0.5f, 0, 0, 0, 0, 3, v);
  EXPECT_NEAR(v[0], 0.2f, 1e-5f);
  EXPECT_EQ(v[1], 0.25f);
  EXPECT_EQ(v[2], 0.25f);
}

// A broken PPM is an error naming the file; after InvalidateTexture a
// rewritten file is read again.
TEST(NativeTexture, BrokenFileAndInvalidate) {
  const std::string path = Dir() + "/broken.ppm";
  std::ofstream(path, std::ios::binary) << "P6 4 4 255\nxyz";
  auto bad = TextureFile::Open(path);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.message().rfind(path + ": PPM/PGM file is short", 0), 0u) << bad.message();
  const std::string p2 = WritePnm("rewrite.ppm", Image(2, 2, 3, 0.f));
  float v[3];
  TextureLookupOptions clamp;
  clamp.swrap = clamp.twrap = TextureWrap::Clamp;
  TextureFile::Open(p2)->Lookup(clamp, 0.5f, 0.5f, 0, 0, 0, 0, 3, v);
  EXPECT_EQ(v[0], 0.f);
  WritePnm("rewrite.ppm", Image(2, 2, 3, 1.f));
  InvalidateTexture(p2);
  TextureFile::Open(p2)->Lookup(clamp, 0.5f, 0.5f, 0, 0, 0, 0, 3, v);
  EXPECT_NEAR(v[0], 1.f, 1e-6f);
}

}  // namespace
}  // namespace shl
