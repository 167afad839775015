// Textures and shadows through the renderer: MakeTexture and friends as RIB
// requests, a checker texture read back at known s/t, and the depth-map
// shadow of a square on a plane against its analytic area.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/reyestest.h"
#include "util/maketexture.h"
#include "util/texture.h"

namespace shl::reyes {
namespace {

void WriteFile(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

const float kCheckA[3] = {0.8f, 0.2f, 0.1f}, kCheckB[3] = {0.1f, 0.3f, 0.9f};

// 64x64 texels, 8x8 squares: A where (i + j) is even.
std::string WriteChecker() {
  Image img(64, 64, 3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const float* c = ((x / 8 + y / 8) % 2) ? kCheckB : kCheckA;
      std::copy(c, c + 3, img.At(x, y));
    }
  const std::string path = TestDir() + "checker.tif";
  EXPECT_TRUE(WriteImage(path, img).ok());
  return path;
}

// A unit patch (s = x, t = y) filling a 64x64 orthographic view, shaded by
// `texture(name, s, t, "width", width)`.
std::string CheckerScene(const std::string& tex, float width) {
  WriteFile(TestDir() + "showtex.sl",
            "surface showtex(string texname = \"\"; float width = 1) {"
            " Ci = color texture(texname, s, t, \"width\", width); Oi = 1; }\n");
  return "Format 64 64 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow 0 1 0 1\n"
         "PixelSamples 1 1\nHider \"hidden\" \"jitter\" 0\nPixelFilter \"box\" 1 1\nShadingInterpolation \"smooth\"\n"
         "WorldBegin\nTranslate 0 0 5\nSurface \"showtex\" \"string texname\" \"" + tex + "\" \"float width\" " + std::to_string(width) +
         "\nPatch \"bilinear\" \"P\" [0 0 0  1 0 0  0 1 0  1 1 0]\nWorldEnd\n";
}

TEST(RenderTexture, MakeTextureThenACheckerAtKnownSt) {
  const std::string picture = WriteChecker(), tex = TestDir() + "checker.tx";
  Rendered r = RenderRib("MakeTexture \"" + picture + "\" \"" + tex + "\" \"periodic\" \"periodic\" \"gaussian\" 2 2\n" +
                         CheckerScene(tex, 1));
  ASSERT_TRUE(r.error.empty()) << r.error;
  auto info = TextureFile::Open(tex);
  ASSERT_TRUE(info) << info.message();
  auto coarse = ReadTextureLevel(tex, 6);  // made down to 1x1
  ASSERT_TRUE(coarse) << coarse.message();
  // Pixel (x, y) sees s = (x + .5) / 64, t = 1 - (y + .5) / 64: the square
  // centres (4 pixels from the edges) have the square's colour.
  int checked = 0;
  for (int y = 3; y < 64; y += 8)
    for (int x = 3; x < 64; x += 8) {
      const int i = x / 8, j = 7 - y / 8;
      const float* want = ((i + j) % 2) ? kCheckB : kCheckA;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx)
          for (int k = 0; k < 3; ++k, ++checked)
            EXPECT_NEAR(r.image.At(x + dx, y + dy)[k], want[k], 0.02f) << x << " " << y << " " << k;
    }
  EXPECT_EQ(checked, 64 * 4 * 3);
  // A footprint 64 pixels wide reads the 1x1 level: the mean colour.
  Rendered wide = RenderRib(CheckerScene(tex, 64));
  ASSERT_TRUE(wide.error.empty()) << wide.error;
  for (int y = 8; y < 64; y += 16)
    for (int x = 8; x < 64; x += 16)
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(wide.image.At(x, y)[k], 0.5f * (kCheckA[k] + kCheckB[k]), 0.02f);
}

TEST(RenderTexture, EnvironmentRequestsWriteMaps) {
  const std::string dir = TestDir();
  Image face(8, 8, 3, 0.5f);
  std::string faces;
  for (const char* f : {"px", "nx", "py", "ny", "pz", "nz"}) {
    ASSERT_TRUE(WriteImage(dir + f + ".tif", face).ok());
    faces += "\"" + dir + f + ".tif\" ";
  }
  Image latlong(16, 8, 3, 0.25f);
  ASSERT_TRUE(WriteImage(dir + "ll.tif", latlong).ok());
  Rendered r = RenderRib("MakeCubeFaceEnvironment " + faces + "\"" + dir + "cube.env\" 95 \"box\" 1 1\n" +
                         "MakeLatLongEnvironment \"" + dir + "ll.tif\" \"" + dir + "ll.env\" \"box\" 1 1\n" +
                         CheckerScene(dir + "ll.env", 1));
  ASSERT_TRUE(r.error.empty()) << r.error;
  auto cube = TextureFile::Open(dir + "cube.env");
  ASSERT_TRUE(cube) << cube.message();
  EXPECT_FLOAT_EQ(cube->cubeFov(), 95);
  EXPECT_EQ(cube->width(), 24);
  EXPECT_EQ(cube->height(), 16);
  EXPECT_NEAR(r.image.At(10, 10)[0], 0.25f, 1e-3f);
}

TEST(RenderTexture, AMissingPictureIsAnErrorOfTheRequestAndWritesNothing) {
  const std::string out = TestDir() + "never.tx";
  Rendered r = RenderRib("MakeTexture \"" + TestDir() + "no-such.tif\" \"" + out +
                         "\" \"periodic\" \"periodic\" \"box\" 1 1\n" + CheckerScene(out, 1));
  EXPECT_NE(r.error.find("MakeTexture: "), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("no-such.tif"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find(":1:"), std::string::npos) << r.error;  // line 1 of the RIB
  EXPECT_FALSE(std::filesystem::exists(out));
  Rendered bad = RenderRib("MakeTexture \"" + WriteChecker() + "\" \"" + out +
                           "\" \"repeat\" \"periodic\" \"box\" 1 1\n" + CheckerScene(out, 1));
  EXPECT_NE(bad.error.find("unknown wrap mode 'repeat'"), std::string::npos) << bad.error;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// ---- depth-map shadows --------------------------------------------------------
//
// The light sits at (0, 0, 10) looking down -z with a 60-degree perspective
// view; a 2x2 square at z = 5 shadows the 8x8 plane z = 0. Seen from the
// light, the square's shadow on the plane is the square scaled by
// 10 / (10 - 5) = 2: [-2, 2]^2, 16 square units. The beauty camera looks
// straight down, orthographically, at [-4, 4]^2 in 256x256 pixels (32
// pixels a unit) and sees the square itself over the middle [-1, 1]^2, so
// the dark pixels are the ring between, 12 square units = 12288 pixels.

const char* kLightCamera = "Projection \"perspective\" \"fov\" 60\nTranslate 0 0 10\nRotate 180 1 0 0\n";
const char* kScene =
    "WorldBegin\n"
    "LightSource \"shadowspot\" 1 \"from\" [0 0 10] \"to\" [0 0 0] \"intensity\" 200 \"coneangle\" 1.0 "
    "\"shadowname\" \"SHADOW\" \"bias\" BIAS \"samples\" 16\n"
    "Surface \"matte\"\n"
    "Polygon \"P\" [-4 -4 0  4 -4 0  4 4 0  -4 4 0]\n"
    "Polygon \"P\" [-1 -1 5  1 -1 5  1 1 5  -1 1 5]\n"
    "WorldEnd\n";

std::string Replace(std::string s, const std::string& what, const std::string& with) {
  for (size_t at; (at = s.find(what)) != std::string::npos;) s.replace(at, what.size(), with);
  return s;
}

// The light camera of kLightCamera as RenderMan matrices (row vectors):
// camera = (x, -y, 10 - z), screen = camera.xy / (z tan 30deg).
DepthMap LightMatrices() {
  DepthMap m;
  m.worldToCamera = {1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0, 0, 0, 10, 1};
  const float k = 1 / std::tan(float(kPi) / 6);
  // worldToCamera * [k 0 0 0; 0 k 0 0; 0 0 1 1; 0 0 0 0]
  m.worldToScreen = {k, 0, 0, 0, 0, -k, 0, 0, 0, 0, -1, -1, 0, 0, 10, 10};
  return m;
}

// The shadow pass: depth from the light, 1024x1024 (the thesis' "Depth Map
// Shadows (1024x1024)"), written as a depth map with the light's matrices
// and turned into a shadow map by MakeShadow in the beauty RIB.
std::string ShadowPass() {
  Rendered z = RenderRib(std::string("Format 1024 1024 1\nPixelSamples 1 1\nHider \"hidden\" \"jitter\" 0\n") + kLightCamera +
                         "Display \"light.tif\" \"file\" \"z\"\n" + Replace(Replace(kScene, "SHADOW", ""), "BIAS", "0"));
  EXPECT_TRUE(z.error.empty()) << z.error;
  EXPECT_EQ(z.image.channels, 1);
  DepthMap m = LightMatrices();
  m.depth = std::move(z.image);
  // The plane is at camera depth 10 everywhere, the square at 5.
  EXPECT_NEAR(m.depth.At(512, 512)[0], 5, 1e-3f);
  EXPECT_NEAR(m.depth.At(200, 512)[0], 10, 1e-3f);
  const std::string file = TestDir() + "light.z";  // a zfile's RIB name: TIFF inside
  EXPECT_TRUE(WriteDepthMap(file, m).ok());
  return file;
}

// The shadowed area in pixels: per pixel the fraction of the unshadowed
// light that is missing (edge pixels count by how much they are covered).
double ShadowedPixels(const Image& shadowed, const Image& unshadowed) {
  double area = 0;
  for (int y = 0; y < shadowed.height; ++y)
    for (int x = 0; x < shadowed.width; ++x) {
      const float lit = unshadowed.At(x, y)[0];
      if (lit > 0) area += std::clamp(1 - shadowed.At(x, y)[0] / lit, 0.f, 1.f);
    }
  return area;
}

TEST(RenderTexture, ShadowOfASquareOnAPlaneCoversTheProjectedArea) {
  const std::string depth = ShadowPass(), shadow = TestDir() + "light.shd";
  const std::string camera =
      "Format 256 256 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -4 4 -4 4\n"
      "PixelSamples 2 2\nTranslate 0 0 20\nRotate 180 1 0 0\n";
  Rendered r = RenderRib("MakeShadow \"" + depth + "\" \"" + shadow + "\"\n" + camera +
                         Replace(Replace(kScene, "SHADOW", shadow), "BIAS", "0.05"));
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(WriteImage(TestDir() + "shadow-beauty.png", r.image).ok());  // to look at
  // A bias beyond the 5 units between square and plane lifts the shadow.
  Rendered lit = RenderRib(camera + Replace(Replace(kScene, "SHADOW", shadow), "BIAS", "6"));
  ASSERT_TRUE(lit.error.empty()) << lit.error;
  // The shadow's edge may sit up to 1.5 map texels off the exact one: the
  // depth pass samples texel centres (the square's edges, at 334.6 and
  // 689.4 texels, become 335 and 689) and the beauty pass shades vertices
  // with a filter footprint of about a micropolygon. One texel on the plane
  // is 2 * 10 tan 30deg / 1024 units, 0.36 pixels here, along an outer edge
  // of 4 * 4 * 32 pixels. (Measured: 12027 pixels.)
  const double texel = 2 * 10 * std::tan(kPi / 6) / 1024 * 32;
  EXPECT_NEAR(ShadowedPixels(r.image, lit.image), 12 * 32 * 32, 1.5 * 4 * 4 * 32 * texel);
  EXPECT_GT(lit.image.At(80, 128)[0], 1.f);      // (-1.5, 0) lit without the shadow,
  EXPECT_LT(r.image.At(80, 128)[0], 1e-4f);      // black in it
  EXPECT_GT(r.image.At(8, 128)[0], 0.5f);        // x = -3.9: lit plane
  EXPECT_NEAR(r.image.At(128, 128)[0], lit.image.At(128, 128)[0], 1e-5f);  // the square's top
  EXPECT_LT(r.image.At(128, 80)[0], 1e-4f);      // (0, -1.5): inside the ring
  EXPECT_LT(ShadowedPixels(lit.image, lit.image), 1);
}

}  // namespace
}  // namespace shl::reyes
