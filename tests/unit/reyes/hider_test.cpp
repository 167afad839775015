// The hider's outputs against known values: arbitrary output variables,
// several displays, depth maps for shadow(), depth filters, Hider "null",
// ClippingPlane.
#include <cfloat>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/reyestest.h"
#include "tests/unit/sl/services_testutil.h"
#include "util/texture.h"

namespace shl::reyes {
namespace {

// Orthographic 32x32 view of [-1,1]^2, box filter, unquantized.
std::string Ortho() {
  return "Format 32 32 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\n"
         "PixelSamples 2 2\nPixelFilter \"box\" 1 1\n";
}
// Samples at the strata centres: a pixel's mean of a linear value is its value at the centre.
const char* kNoJitter = "Hider \"hidden\" \"jitter\" 0\n";

// A square covering the view at depth z.
std::string Square(double z) {
  const std::string zs = std::to_string(z);
  return "Polygon \"P\" [-1 -1 " + zs + "  1 -1 " + zs + "  1 1 " + zs + "  -1 1 " + zs + "]\n";
}

void WriteAovShader() {
  std::ofstream(TestDir() + "aovs.sl") << "surface aovs(output varying color _occ = 0; output varying float myvar = 0)\n"
                                          "{ _occ = color(0.25, 0.5, 0.75); myvar = 0.125 + s; Ci = Cs; Oi = Os; }\n";
}

TEST(Hider, ShaderOutputVariablesReachTheirDisplaysWithTheirNames) {
  WriteAovShader();
  const std::string aovPath = TestDir() + "aov.exr", second = TestDir() + "second.tif";
  const std::string rib = Ortho() + kNoJitter + "DisplayChannel \"float myvar\"\nDisplay \"primary.tif\" \"file\" \"rgba\"\n" +
                          "Display \"+" + aovPath + "\" \"openexr\" \"color _occ,myvar,a\"\n" +
                          "Display \"+" + second + "\" \"tiff\" \"varying float s,z\"\n" +
                          "WorldBegin\nShadingInterpolation \"smooth\"\nSurface \"aovs\"\nColor [0.5 0.5 0.5]\n" +
                          "Polygon \"P\" [-1 -1 2  0 -1 2  0 1 2  -1 1 2]  \"st\" [0 0  1 0  1 1  0 1]\nWorldEnd\n";
  Rendered r = RenderRib(rib);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_NEAR(r.image.At(8, 16)[0], 0.5, 1e-5);

  auto info = ReadImageInfo(aovPath);
  ASSERT_TRUE(info) << info.message();
  ASSERT_EQ(info->channels, 5);
  // OpenEXR keeps the names (it orders them itself).
  std::vector<std::string> names = info->channelNames;
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"A", "_occ.B", "_occ.G", "_occ.R", "myvar"}));
  auto aov = ReadImage(aovPath);
  ASSERT_TRUE(aov) << aov.message();
  auto channel = [&](const std::string& name) {
    for (size_t c = 0; c < info->channelNames.size(); ++c)
      if (info->channelNames[c] == name) return int(c);
    return -1;
  };
  const int occR = channel("_occ.R"), occB = channel("_occ.B"), my = channel("myvar"), a = channel("A");
  // Left half: the polygon (x in [-1, 0], s from 0 to 1 across it); right half empty.
  for (int x : {2, 7, 12}) {
    const float* p = aov->At(x, 10);
    EXPECT_NEAR(p[occR], 0.25, 1e-3);  // half float
    EXPECT_NEAR(p[occB], 0.75, 1e-3);
    EXPECT_NEAR(p[a], 1, 1e-3);
    EXPECT_NEAR(p[my], 0.125 + (x + 0.5) / 16, 2e-3) << x;
  }
  EXPECT_EQ(aov->At(24, 10)[occR], 0.f);
  EXPECT_EQ(aov->At(24, 10)[a], 0.f);

  auto s = ReadImage(second);
  ASSERT_TRUE(s) << s.message();
  ASSERT_EQ(s->channels, 2);
  EXPECT_NEAR(s->At(4, 3)[0], 4.5 / 16, 1e-4);  // s, a float TIFF
  EXPECT_NEAR(s->At(4, 3)[1], 2, 1e-5);         // z
}

TEST(Hider, UndeclaredChannelIsOneWarningAndTheOtherDisplaysStillWrite) {
  const std::string ok = TestDir() + "ok.tif";
  sl::testing::Recorder cap;
  Rendered r;
  {
    ScopedErrorHandler scope(&cap);
    r = RenderRib(Ortho() + "Display \"p.tif\" \"file\" \"rgb\"\nDisplay \"+" + TestDir() + "bad.tif\" \"file\" \"nosuch\"\n" +
                  "Display \"+" + ok + "\" \"file\" \"Ci\"\nWorldBegin\nSurface \"constant\"\n" + Square(1) + "WorldEnd\n");
  }
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(cap.messages.size(), 1u);
  EXPECT_NE(cap.messages[0].find("\"nosuch\" is not declared"), std::string::npos) << cap.messages[0];
  EXPECT_FALSE(std::filesystem::exists(TestDir() + "bad.tif"));
  auto img = ReadImage(ok);
  ASSERT_TRUE(img) << img.message();
  EXPECT_EQ(img->channels, 3);
  EXPECT_NEAR(img->At(5, 5)[1], 1, 1e-5);
}

// Two opaque squares at depth 2 and 3, the nearer covering the left half.
std::string TwoLayers(const std::string& hider) {
  return Ortho() + hider + "\nWorldBegin\nSurface \"constant\"\n" +
         "Polygon \"P\" [-1 -1 2  0 -1 2  0 1 2  -1 1 2]\n" + Square(3) + "WorldEnd\n";
}

float DepthAt(const std::string& hider, int x, int y) {
  const std::string z = TestDir() + "depth.tif";
  Rendered r = RenderRib("Display \"p.tif\" \"file\" \"rgba\"\nDisplay \"+" + z + "\" \"file\" \"z\"\n" + TwoLayers(hider));
  EXPECT_TRUE(r.error.empty()) << r.error;
  auto img = ReadImage(z);
  EXPECT_TRUE(img) << img.message();
  return img ? img->At(x, y)[0] : -1;
}

TEST(Hider, DepthFiltersMinMaxAverageMidpoint) {
  // Pixel 15 straddles the edge x = 0 (samples at 15.25 and 15.75 of 32 would
  // be on either side only with jitter off: the edge is at pixel 16).
  EXPECT_NEAR(DepthAt("Hider \"hidden\" \"depthfilter\" \"min\"", 4, 4), 2, 1e-5);
  EXPECT_NEAR(DepthAt("Hider \"hidden\" \"depthfilter\" \"max\"", 4, 4), 2, 1e-5);
  EXPECT_NEAR(DepthAt("Hider \"hidden\" \"depthfilter\" \"midpoint\"", 4, 4), 2.5, 1e-5);
  // Behind only the far square, midpoint has no second surface.
  EXPECT_EQ(DepthAt("Hider \"hidden\" \"depthfilter\" \"midpoint\"", 24, 4), FLT_MAX);
  EXPECT_NEAR(DepthAt("Hider \"hidden\" \"depthfilter\" \"min\"", 24, 4), 3, 1e-5);
  // A pixel whose samples see 2 and 3 in equal numbers: the edge at x = 0
  // runs through the middle of pixel 16 when the view is shifted half a pixel.
  const std::string shifted = "ScreenWindow -1.03125 0.96875 -1 1\n";
  auto edge = [&](const char* f) {
    return DepthAt(std::string("Hider \"hidden\" \"jitter\" 0 \"depthfilter\" \"") + f + "\"\n" + shifted, 16, 4);
  };
  EXPECT_NEAR(edge("min"), 2, 1e-5);
  EXPECT_NEAR(edge("max"), 3, 1e-5);
  EXPECT_NEAR(edge("average"), 2.5, 1e-5);
}

TEST(Hider, ZfileIsADepthMapShadowReadsWithTheCameraMatrices) {
  // A perspective light camera looking down +z from (0, 0, -1) in world
  // space, a square at world z = 2 (depth 3).
  const std::string zfile = TestDir() + "light.z";
  const std::string rib = "Format 32 16 1\nProjection \"perspective\" \"fov\" 60\nPixelSamples 2 2\n"
                          "Display \"" + zfile + "\" \"zfile\" \"z\"\nTranslate 0 0 1\nWorldBegin\n" + Square(2) +
                          "WorldEnd\n";
  Renderer renderer(RendererConfig{TestDir(), SHL_SOURCE_DIR "/shaders"});
  ASSERT_TRUE(ri::ParseRibString(rib, renderer).ok());
  ASSERT_TRUE(renderer.Result().ok()) << renderer.Result().message();
  auto map = ReadDepthMap(zfile);
  ASSERT_TRUE(map) << map.message();
  ASSERT_EQ(map->depth.width, 32);
  ASSERT_EQ(map->depth.height, 16);
  // World point (0.2, -0.1, 2): camera (0.2, -0.1, 3); its pixel from the
  // projection (screen window x in [-2, 2], y in [-1, 1] for aspect 2).
  const float Pw[3] = {0.2f, -0.1f, 2.f};
  const auto& m = map->worldToScreen;
  const float X = Pw[0] * m[0] + Pw[1] * m[4] + Pw[2] * m[8] + m[12];
  const float Y = Pw[0] * m[1] + Pw[1] * m[5] + Pw[2] * m[9] + m[13];
  const float W = Pw[0] * m[3] + Pw[1] * m[7] + Pw[2] * m[11] + m[15];
  const double focal = 1 / std::tan(30 * kPi / 180);
  EXPECT_NEAR(0.5 * (X / W + 1), (focal * 0.2 / 3 + 2) / 4, 1e-5);
  EXPECT_NEAR(0.5 * (1 - Y / W), (1 - focal * -0.1 / 3) / 2, 1e-5);
  const auto& c = map->worldToCamera;
  EXPECT_NEAR(Pw[2] * c[10] + c[14], 3, 1e-6);
  EXPECT_NEAR(map->depth.At(16, 8)[0], 3, 1e-5);
}

TEST(Hider, ZfileOfACropMapsTheCropRegion) {
  const std::string zfile = TestDir() + "crop.z";
  const std::string rib = "Format 32 32 1\nProjection \"orthographic\"\nCropWindow 0.5 1 0 0.25\n"
                          "Display \"" + zfile + "\" \"shadow\" \"z\"\nWorldBegin\n" + Square(2) + "WorldEnd\n";
  Renderer renderer(RendererConfig{TestDir(), SHL_SOURCE_DIR "/shaders"});
  ASSERT_TRUE(ri::ParseRibString(rib, renderer).ok());
  ASSERT_TRUE(renderer.Result().ok()) << renderer.Result().message();
  auto map = ReadDepthMap(zfile);
  ASSERT_TRUE(map) << map.message();
  ASSERT_EQ(map->depth.width, 16);
  ASSERT_EQ(map->depth.height, 8);
  // World (0.5, 0.75): full-image pixel (24, 4), crop pixel (8, 4) of 16 x 8.
  const auto& m = map->worldToScreen;
  const float X = 0.5f * m[0] + 0.75f * m[4] + 2 * m[8] + m[12], Y = 0.5f * m[1] + 0.75f * m[5] + 2 * m[9] + m[13];
  const float W = 0.5f * m[3] + 0.75f * m[7] + 2 * m[11] + m[15];
  EXPECT_NEAR(0.5 * (X / W + 1) * 16, 8, 1e-4);
  EXPECT_NEAR(0.5 * (1 - Y / W) * 8, 4, 1e-4);
}

TEST(Hider, NullHiderWritesNoImageButShades) {
  const std::string out = TestDir() + "null.tif", baked = TestDir() + "null.ptc";
  std::ofstream(TestDir() + "bakes.sl") << "surface bakes(string f = \"\") { float r = 1; bake3d(f, \"\", P, N, \"r\", r); Ci = 1; Oi = 1; }\n";
  std::filesystem::remove(baked);
  const std::string rib = Ortho() + "Hider \"null\"\nDisplay \"" + out + "\" \"file\" \"rgba\"\nWorldBegin\n" +
                          "Surface \"bakes\" \"string f\" \"" + baked + "\"\n" + Square(2) + "WorldEnd\n";
  Renderer renderer(RendererConfig{TestDir(), SHL_SOURCE_DIR "/shaders"});
  ASSERT_TRUE(ri::ParseRibString(rib, renderer).ok());
  ASSERT_TRUE(renderer.Result().ok()) << renderer.Result().message();
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_TRUE(std::filesystem::exists(baked));
  ASSERT_EQ(renderer.Frames().size(), 1u);
  EXPECT_GT(renderer.Frames()[0].grids, 0);
  EXPECT_TRUE(renderer.Frames()[0].written.empty());
}

TEST(Hider, ClippingPlaneDropsTheNegativeSide) {
  // The plane x = 0.5 of world space facing -x keeps x < 0.5: 3/4 of the square.
  // ClippingPlane is an option: before WorldBegin, in the camera's space.
  Rendered r = RenderRib(Ortho() + "ClippingPlane 0.5 0 0  -1 0 0\nWorldBegin\nSurface \"constant\"\n" + Square(2) + "WorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  double sum = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) sum += r.image.At(x, y)[3];
  EXPECT_NEAR(sum, 0.75 * 32 * 32, 1e-6);
  EXPECT_EQ(r.image.At(28, 5)[3], 0.f);
  EXPECT_EQ(r.image.At(20, 5)[3], 1.f);
}

}  // namespace
}  // namespace shl::reyes
