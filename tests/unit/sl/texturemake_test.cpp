// Texture making (util/maketexture.h) and the lookups that depend on how a
// file was made: filter widths of the MIP levels, the average at large
// footprints, "lerp", cube-face environments in RenderMan's orientation,
// shadow maps that keep their matrices.
#include <cmath>

#include <gtest/gtest.h>

#include "renderer/sl/texturing.h"
#include "services_testutil.h"
#include "util/imageio.h"
#include "util/maketexture.h"
#include "util/texture.h"

namespace shl::sl {
namespace {

using testing::Grid;
using testing::RunOnGrid;
using testing::ScratchDir;
using testing::StGrid;

// 0/1 vertical stripes `period` texels wide.
Image Stripes(int w, int h, int period) {
  Image img(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.At(x, y)[0] = float((x / period) % 2);
  return img;
}

TEST(TextureMake, FilterWidthsAreInTexelsOfTheLevelMade) {
  ScratchDir dir;
  // Stripes two texels wide: a box one level-1 texel wide (two level-0
  // texels) stays inside a stripe, one two texels wide straddles two.
  TextureMakeOptions narrow, wide;
  wide.swidth = wide.twidth = 2;
  ASSERT_TRUE(MakeTexture(Stripes(16, 16, 2), dir / "n.tx", narrow).ok());
  ASSERT_TRUE(MakeTexture(Stripes(16, 16, 2), dir / "w.tx", wide).ok());
  auto n1 = ReadTextureLevel(dir / "n.tx", 1), w1 = ReadTextureLevel(dir / "w.tx", 1);
  ASSERT_TRUE(n1 && w1);
  ASSERT_EQ(n1->width, 8);
  for (int x = 1; x < 7; ++x) {
    EXPECT_NEAR(n1->At(x, 4)[0], float(x % 2), 1e-5f) << x;
    EXPECT_NEAR(w1->At(x, 4)[0], 0.5f, 1e-5f) << x;
  }
  // Every level down to 1x1, each the mean of the stripes.
  auto last = ReadTextureLevel(dir / "n.tx", 4);
  ASSERT_TRUE(last) << last.message();
  EXPECT_EQ(last->width, 1);
  EXPECT_NEAR(last->pixels[0], 0.5f, 1e-5f);
  EXPECT_FALSE(ReadTextureLevel(dir / "n.tx", 5));
}

TEST(TextureMake, BadOptionsAndPicturesAreRefusedWithoutAFile) {
  ScratchDir dir;
  TextureMakeOptions o;
  o.swrap = "repeat";
  EXPECT_NE(MakeTexture(Stripes(4, 4, 1), dir / "a.tx", o).message().find("unknown wrap mode 'repeat'"),
            std::string::npos);
  o = {};
  o.filter = "lanczos9";
  EXPECT_NE(MakeTexture(Stripes(4, 4, 1), dir / "a.tx", o).message().find("unknown filter 'lanczos9'"),
            std::string::npos);
  o = {};
  o.swidth = 0;
  EXPECT_FALSE(MakeTexture(Stripes(4, 4, 1), dir / "a.tx", o).ok());
  Status missing = MakeTextureFile(dir / "none.tif", dir / "a.tx", {});
  EXPECT_NE(missing.message().find("none.tif"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "a.tx"));
  EXPECT_EQ(TextureFilterName("RiCatmullRomFilter"), "catmull-rom");
  EXPECT_EQ(TextureFilterName("separable-catmull-rom"), "catmull-rom");
  EXPECT_EQ(TextureFilterName("RiGaussianFilter"), "gaussian");
}

// A 64x64 checker of 8x8-texel squares: the check centres give 0 and 1, a
// footprint of the whole map (or "width" that widens a small one) the mean.
TEST(TextureMake, LargeFootprintsReadTheAverageLevel) {
  ScratchDir dir;
  Image img(64, 64, 1);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) img.At(x, y)[0] = float(((x / 8) + (y / 8)) % 2);
  const std::string file = dir / "checker.tx";
  TextureMakeOptions o;
  o.swrap = o.twrap = "periodic";
  ASSERT_TRUE(MakeTexture(img, file, o).ok());
  // 8x8 points on the check centres, one square apart: footprint = 1 square.
  Grid fine = StGrid(8, 8, 0.5f / 8, 7.5f / 8, 0.5f / 8, 7.5f / 8);
  auto sh = RunOnGrid(
      "surface t(string name = \"\"; output varying float a = 0; output varying float w = 0;"
      "          output varying float one = 0; output varying float blend = 0; output varying float nearest = 0) {"
      " a = float texture(name, s, t, \"width\", 0.25);"
      " w = float texture(name, s, t, \"width\", 16);"
      " one = float texture(name, s, t, \"width\", 0.25, \"lerp\", 0);"
      " blend = float texture(name, s, t, \"width\", 1.3);"
      " nearest = float texture(name, s, t, \"width\", 1.3, \"lerp\", 0); }",
      fine, {{"name", file}});
  ASSERT_TRUE(sh);
  for (int i = 0; i < fine.n(); ++i) {
    const int cx = i % 8, cy = i / 8;
    EXPECT_NEAR(sh->Value("a")[i], float((cx + cy) % 2), 0.02f) << i;
    EXPECT_NEAR(sh->Value("one")[i], float((cx + cy) % 2), 0.02f) << i;
    EXPECT_NEAR(sh->Value("w")[i], 0.5f, 0.02f) << i;  // 16 squares wide: the 1x1 level
    // A footprint of 1.3 texels of the 8x8 level (one texel a check) falls
    // between it and the 4x4 level (0.5 everywhere): "lerp" 0 reads one
    // level (measured: the 4x4 one), the default blends the two (0.15/0.85).
    EXPECT_NEAR(sh->Value("nearest")[i], 0.5f, 0.02f) << i;
    EXPECT_GT(std::abs(sh->Value("blend")[i] - 0.5f), 0.2f) << i;
  }
  Grid whole = StGrid(2, 2, 0.25f, 1.25f, 0.25f, 1.25f);
  auto big = RunOnGrid("surface t(string name = \"\"; output varying float a = 0) { a = float texture(name, s, t); }",
                       whole, {{"name", file}});
  ASSERT_TRUE(big);
  for (int i = 0; i < whole.n(); ++i) EXPECT_NEAR(big->Value("a")[i], 0.5f, 0.02f) << i;
}

// "samples" with a named filter: a footprint three checks wide centred on
// a white check, against the filter-weighted integral of the checker
// computed here by brute force (a box sees 5 white checks of 9).
TEST(TextureMake, SamplesWeighTheFootprintByTheNamedFilter) {
  ScratchDir dir;
  Image img(64, 64, 1);
  auto checker = [](float s, float t) { return float((int(std::floor(8 * s)) + int(std::floor(8 * t))) % 2 == 0); };
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) img.At(x, y)[0] = checker((x + 0.5f) / 64, (y + 0.5f) / 64);
  const std::string file = dir / "checker.tx";
  ASSERT_TRUE(MakeTexture(img, file, "periodic").ok());
  const float s0 = 4.5f / 8, t0 = 2.5f / 8, d = 1.5f / 8;  // check (4, 2) is white
  Grid g;
  g.u = 1, g.v = 1;
  g.topology = false;
  g.s = {s0}, g.t = {t0};
  const char* filters[] = {"box", "gaussian", "triangle", "disk", "radial-bspline"};
  std::vector<float> got;
  for (const char* f : filters) {
    auto sh = RunOnGrid(std::string("surface t(string name = \"\"; output varying float val = 0) {"
                                    " float d = ") + std::to_string(d) + ";"
                            " val = float texture(name, s - d, t - d, s + d, t - d, s - d, t + d, s + d, t + d,"
                            " \"samples\", 256, \"filter\", \"" + f + "\"); }",
                        g, {{"name", file}});
    ASSERT_TRUE(sh) << f;
    // The weights of FilterWeight, written out again over a 600x600 grid.
    double num = 0, den = 0;
    for (int y = 0; y < 600; ++y)
      for (int x = 0; x < 600; ++x) {
        const double a = (x + 0.5) / 600 - 0.5, b = (y + 0.5) / 600 - 0.5, r = 2 * std::sqrt(a * a + b * b);
        double w = 1;
        if (std::string(f) == "gaussian") w = std::exp(-2 * r * r);
        if (std::string(f) == "triangle") w = (1 - 2 * std::abs(a)) * (1 - 2 * std::abs(b));
        if (std::string(f) == "disk") w = r <= 1;
        if (std::string(f) == "radial-bspline") {
          const double q = 2 * r;
          w = q < 1 ? (4 - 6 * q * q + 3 * q * q * q) / 6 : q < 2 ? std::pow(2 - q, 3) / 6 : 0;
        }
        num += w * checker(float(s0 + 2 * d * a), float(t0 + 2 * d * b));
        den += w;
      }
    got.push_back(sh->Value("val")[0]);
    EXPECT_NEAR(got.back(), num / den, 0.03) << f;
  }
  EXPECT_NEAR(got[0], 5.f / 9, 0.03f);  // box
  // A gaussian weighs the four black edge neighbours well above the white
  // corners: 0.50 against the box's 0.56 (measured 0.513 and 0.541: each
  // cell's own lookup blurs the checks a little).
  EXPECT_LT(got[1], got[0] - 0.015f);
}

// environment() with "samples": a footprint straddling the lat-long seam
// (longitude 0, +x) of a map that is 1 left of s = 0.5 and 0 right of it
// reads both sides, wrapping around in s.
TEST(TextureMake, EnvironmentSamplesWrapAcrossTheSeam) {
  ScratchDir dir;
  Image img(64, 32, 1);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) img.At(x, y)[0] = x < 32 ? 1.f : 0.f;
  const std::string file = dir / "half.env";
  ASSERT_TRUE(MakeLatLongEnvironment(img, file, {}).ok());
  Grid g;
  g.u = 1, g.v = 1;
  g.topology = false;
  g.s = {0}, g.t = {0};
  auto sh = RunOnGrid(
      "surface t(string name = \"\"; output varying float box = 0; output varying float plain = 0) {"
      " float a = radians(20), b = radians(10);"
      " vector D1 = vector(cos(-a) * cos(b), sin(-a) * cos(b), sin(b)), D2 = vector(cos(a) * cos(b), sin(a) * cos(b), sin(b));"
      " vector D3 = vector(D1[0], D1[1], -D1[2]), D4 = vector(D2[0], D2[1], -D2[2]);"
      " box = float environment(name, D1, D2, D3, D4, \"samples\", 64, \"filter\", \"box\");"
      " plain = float environment(name, vector(1, 0, 0)); }",
      g, {{"name", file}});
  ASSERT_TRUE(sh);
  EXPECT_NEAR(sh->Value("box")[0], 0.5f, 0.05f);
  EXPECT_NEAR(sh->Value("plain")[0], 0.5f, 0.05f);  // +x: on the seam, texels 63 and 0 blended
}

// RISpec's cube faces: a left-handed camera at the centre looking along each
// axis, image right and up as below (typed from the specification, not
// taken from the code under test).
struct Face {
  Vec3 forward, right, up;
};
const Face kFaces[6] = {
    {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}},  // px
    {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},  // nx
    {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},  // py
    {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},  // ny
    {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},   // pz
    {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}}, // nz
};

TEST(TextureMake, CubeFacesAreLookedUpInRenderMansOrientation) {
  ScratchDir dir;
  // Face k: R = image x, G = image y (0 top .. 1 bottom), B = k / 5.
  const int w = 16;
  std::array<Image, 6> faces;
  for (int k = 0; k < 6; ++k) {
    faces[k] = Image(w, w, 3);
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x) {
        float* p = faces[k].At(x, y);
        p[0] = (x + 0.5f) / w, p[1] = (y + 0.5f) / w, p[2] = k / 5.f;
      }
  }
  const std::string file = dir / "cube.env";
  ASSERT_TRUE(MakeCubeFaceEnvironment(faces, file, 90, {}).ok());
  auto tex = TextureFile::Open(file);
  ASSERT_TRUE(tex) << tex.message();
  EXPECT_FLOAT_EQ(tex->cubeFov(), 90);
  // The six axes (face centres) and, per face, a direction half way to the
  // right edge and a quarter of the way to the top.
  Grid g;
  g.u = 12, g.v = 1;
  g.topology = false;
  for (int k = 0; k < 6; ++k) {
    Vec3 a = kFaces[k].forward, b = kFaces[k].forward + 0.5f * kFaces[k].right + 0.25f * kFaces[k].up;
    g.N.insert(g.N.end(), {a.x, a.y, a.z, b.x, b.y, b.z});
  }
  auto sh = RunOnGrid(
      "surface t(string name = \"\"; output varying color c = 0) { c = color environment(name, vector N); }", g,
      {{"name", file}});
  ASSERT_TRUE(sh);
  for (int k = 0; k < 6; ++k) {
    const float* axis = sh->Value("c") + 3 * (2 * k);
    const float* off = sh->Value("c") + 3 * (2 * k + 1);
    EXPECT_NEAR(axis[0], 0.5f, 1e-3f) << k;
    EXPECT_NEAR(axis[1], 0.5f, 1e-3f) << k;
    EXPECT_NEAR(axis[2], k / 5.f, 1e-4f) << k;
    EXPECT_NEAR(off[0], 0.75f, 1e-3f) << k;   // right: +x in the image
    EXPECT_NEAR(off[1], 0.375f, 1e-3f) << k;  // up: towards the top row
    EXPECT_NEAR(off[2], k / 5.f, 1e-4f) << k;
  }
}

TEST(TextureMake, WideFieldOfViewCubeFacesShrinkTowardsTheCentre) {
  ScratchDir dir;
  std::array<Image, 6> faces;
  for (int k = 0; k < 6; ++k) {
    faces[k] = Image(8, 8, 1);
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) faces[k].At(x, y)[0] = (x + 0.5f) / 8;
  }
  const std::string file = dir / "cube.env";
  ASSERT_TRUE(MakeCubeFaceEnvironment(faces, file, 120, {}).ok());
  // On pz, direction (tan 30deg, 0, 1) is the right edge of a 60-degree
  // half view: s = 0.5 + 0.5 * tan30 / tan60 = 2/3.
  Grid g;
  g.u = 1, g.v = 1;
  g.topology = false;
  g.N = {std::tan(float(kPi) / 6), 0, 1};
  auto sh = RunOnGrid(
      "surface t(string name = \"\"; output varying float c = 0) { c = float environment(name, vector N); }", g,
      {{"name", file}});
  ASSERT_TRUE(sh);
  EXPECT_NEAR(sh->Value("c")[0], 2.f / 3, 1e-3f);
  EXPECT_FALSE(MakeCubeFaceEnvironment(faces, dir / "bad.env", 60, {}).ok());
  faces[3] = Image(4, 4, 1);
  EXPECT_NE(MakeCubeFaceEnvironment(faces, dir / "bad.env", 90, {}).message().find("cube face ny"),
            std::string::npos);
}

TEST(TextureMake, ShadowMapKeepsDepthsAndMatrices) {
  ScratchDir dir;
  DepthMap m;
  m.depth = Image(20, 10, 1);
  for (int k = 0; k < 200; ++k) m.depth.pixels[k] = 1 + 0.25f * k;
  for (int k = 0; k < 16; ++k) m.worldToCamera[k] = float(k + 1), m.worldToScreen[k] = float(2 * k - 7);
  ASSERT_TRUE(WriteDepthMap(dir / "z.exr", m).ok());
  ASSERT_TRUE(MakeShadowFile(dir / "z.exr", dir / "z.shd").ok());
  auto back = ReadDepthMap(dir / "z.shd");
  ASSERT_TRUE(back) << back.message();
  EXPECT_EQ(back->depth.width, 20);
  EXPECT_EQ(back->depth.pixels, m.depth.pixels);
  EXPECT_EQ(back->worldToCamera, m.worldToCamera);
  EXPECT_EQ(back->worldToScreen, m.worldToScreen);
  EXPECT_FALSE(ReadTextureLevel(dir / "z.shd", 1));  // one level: depths are not averaged
  // A picture without matrices is not a depth map.
  ASSERT_TRUE(WriteImage(dir / "plain.exr", Stripes(4, 4, 1)).ok());
  EXPECT_NE(MakeShadowFile(dir / "plain.exr", dir / "p.shd").message().find("not a depth map"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "p.shd"));
}

}  // namespace
}  // namespace shl::sl
