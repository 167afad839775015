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

// Renders to the RIB's own displays (no override).
RendererConfig DirectConfig() {
  RendererConfig c;
  c.ribDir = TestDir();
  c.standardShaderPath = SHL_SOURCE_DIR "/shaders";
  return c;
}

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

TEST(Hider, ADisplayWithItsOwnFilterIsFilteredWithIt) {
  // A disk of radius 0.5 (8 pixels): the box-filtered primary has nothing
  // beyond the edge, the second display's 4-wide gaussian spreads it; both keep the area.
  const std::string soft = TestDir() + "soft.tif";
  Rendered r = RenderRib(Ortho() + "Display \"p.tif\" \"file\" \"rgba\"\nDisplay \"+" + soft +
                         "\" \"file\" \"a\" \"string filter\" \"gaussian\" \"float[2] filterwidth\" [4 4]\n"
                         "WorldBegin\nSurface \"constant\"\nTranslate 0 0 1\nDisk 0 0.5 360\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  auto g = ReadImage(soft);
  ASSERT_TRUE(g) << g.message();
  ASSERT_EQ(g->channels, 1);
  double box = 0, gauss = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) box += r.image.At(x, y)[3], gauss += g->At(x, y)[0];
  EXPECT_NEAR(box, kPi * 64, kPi * 64 * 0.01);
  // 4 samples a pixel: the sums over the ~50 rim pixels move by about 1%
  // with where the rim's vertices fall (at 16x16 samples both are within
  // 0.3% of the area).
  EXPECT_NEAR(gauss, kPi * 64, kPi * 64 * 0.015);
  EXPECT_EQ(r.image.At(16, 6)[3], 0.f);  // 1.5 pixels beyond the edge
  EXPECT_GT(g->At(16, 6)[0], 0.02f);
  EXPECT_NEAR(g->At(16, 16)[0], 1, 1e-5);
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

// Renders rib to its own displays and reads the depth map at path.
Expected<DepthMap> RenderDepthMap(const std::string& rib, const std::string& path) {
  Renderer renderer(DirectConfig());
  if (Status s = ri::ParseRibString(rib, renderer); !s.ok()) return s;
  if (!renderer.Result().ok()) return renderer.Result();
  return ReadDepthMap(path);
}

// Where world point Pw lands in the map: (s, t) in [0, 1]^2, as shadow() projects.
void MapPoint(const DepthMap& map, const float Pw[3], double* s, double* t) {
  const auto& m = map.worldToScreen;
  const double X = Pw[0] * m[0] + Pw[1] * m[4] + Pw[2] * m[8] + m[12];
  const double Y = Pw[0] * m[1] + Pw[1] * m[5] + Pw[2] * m[9] + m[13];
  const double W = Pw[0] * m[3] + Pw[1] * m[7] + Pw[2] * m[11] + m[15];
  *s = 0.5 * (X / W + 1), *t = 0.5 * (1 - Y / W);
}

TEST(Hider, ZfileIsADepthMapShadowReadsWithTheCameraMatrices) {
  // A perspective light camera looking down +z from (0, 0, -1) in world
  // space, a square at world z = 2 (depth 3).
  const std::string zfile = TestDir() + "light.z";
  const std::string rib = "Format 32 16 1\nProjection \"perspective\" \"fov\" 60\nPixelSamples 2 2\n"
                          "Display \"" + zfile + "\" \"zfile\" \"z\"\nTranslate 0 0 1\nWorldBegin\n" + Square(2) +
                          "WorldEnd\n";
  auto map = RenderDepthMap(rib, zfile);
  ASSERT_TRUE(map) << map.message();
  ASSERT_EQ(map->depth.width, 32);
  ASSERT_EQ(map->depth.height, 16);
  // World point (0.2, -0.1, 2): camera (0.2, -0.1, 3); its pixel from the
  // projection (screen window x in [-2, 2], y in [-1, 1] for aspect 2).
  const float Pw[3] = {0.2f, -0.1f, 2.f};
  double s, t;
  MapPoint(*map, Pw, &s, &t);
  const double focal = 1 / std::tan(30 * kPi / 180);
  EXPECT_NEAR(s, (focal * 0.2 / 3 + 2) / 4, 1e-5);
  EXPECT_NEAR(t, (1 - focal * -0.1 / 3) / 2, 1e-5);
  const auto& c = map->worldToCamera;
  EXPECT_NEAR(Pw[2] * c[10] + c[14], 3, 1e-6);
  EXPECT_NEAR(map->depth.At(16, 8)[0], 3, 1e-5);
}

TEST(Hider, ShadowReadsTheZfileOfAShadowPass) {
  // The light at the world origin looking down +z at a square [-1, 1]^2 at
  // z = 5 over a floor at z = 10; midpoint depth, so the floor does not
  // shadow itself. The beauty pass looks straight at the floor
  // (orthographic, [-4, 4]^2): the shadow is the square's [-2, 2]^2.
  const std::string zfile = TestDir() + "spot.z";
  const std::string floor = "Polygon \"P\" [-8 -8 10  8 -8 10  8 8 10  -8 8 10]\n";
  auto map = RenderDepthMap("Format 64 64 1\nProjection \"perspective\" \"fov\" 90\nPixelSamples 2 2\n"
                            "Hider \"hidden\" \"depthfilter\" \"midpoint\"\nDisplay \"" + zfile +
                                "\" \"zfile\" \"z\"\nWorldBegin\n" + Square(5) + floor + "WorldEnd\n",
                            zfile);
  ASSERT_TRUE(map) << map.message();
  EXPECT_NEAR(map->depth.At(32, 32)[0], 7.5, 1e-4);
  std::ofstream(TestDir() + "shadowed.sl") << "surface shadowed(string map = \"\") { Ci = 1 - shadow(map, P); Oi = 1; }\n";
  Rendered r = RenderRib("Format 32 32 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\n"
                         "ScreenWindow -4 4 -4 4\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\nWorldBegin\n"
                         "Surface \"shadowed\" \"string map\" \"" + zfile + "\"\n" + floor + "WorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  double dark = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) dark += 1 - r.image.At(x, y)[0];
  // [-2, 2]^2 is 16 x 16 pixels; a texel of the map is 20/64 units (1.25
  // pixels) on the floor, and the depth's min filter and shadow()'s
  // filter widen the shadow by about one on each side.
  EXPECT_GT(dark, 16 * 16);
  EXPECT_LT(dark, (16 + 2 * 1.25) * (16 + 2 * 1.25));
  EXPECT_NEAR(r.image.At(16, 16)[0], 0, 1e-5);
  EXPECT_NEAR(r.image.At(21, 16)[0], 0, 1e-5);  // x in [1.25, 1.5]: inside
  EXPECT_NEAR(r.image.At(26, 16)[0], 1, 1e-5);  // x in [2.5, 2.75]: two texels outside
  EXPECT_NEAR(r.image.At(3, 3)[0], 1, 1e-5);
}

TEST(Hider, ZfileOfACropMapsTheCropRegion) {
  const std::string zfile = TestDir() + "crop.z";
  const std::string rib = "Format 32 32 1\nProjection \"orthographic\"\nCropWindow 0.5 1 0 0.25\n"
                          "Display \"" + zfile + "\" \"shadow\" \"z\"\nWorldBegin\n" + Square(2) + "WorldEnd\n";
  auto map = RenderDepthMap(rib, zfile);
  ASSERT_TRUE(map) << map.message();
  ASSERT_EQ(map->depth.width, 16);
  ASSERT_EQ(map->depth.height, 8);
  // World (0.5, 0.75): full-image pixel (24, 4), crop pixel (8, 4) of 16 x 8.
  const float Pw[3] = {0.5f, 0.75f, 2.f};
  double s, t;
  MapPoint(*map, Pw, &s, &t);
  EXPECT_NEAR(s * 16, 8, 1e-4);
  EXPECT_NEAR(t * 8, 4, 1e-4);
}

TEST(Hider, NullHiderWritesNoImageButShades) {
  const std::string out = TestDir() + "null.tif", baked = TestDir() + "null.ptc";
  std::ofstream(TestDir() + "bakes.sl") << "surface bakes(string f = \"\") { float r = 1; bake3d(f, \"\", P, N, \"r\", r); Ci = 1; Oi = 1; }\n";
  std::filesystem::remove(baked);
  const std::string rib = Ortho() + "Hider \"null\"\nDisplay \"" + out + "\" \"file\" \"rgba\"\nWorldBegin\n" +
                          "Surface \"bakes\" \"string f\" \"" + baked + "\"\n" + Square(2) + "WorldEnd\n";
  Renderer renderer(DirectConfig());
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

// The mean over pixel column px (of 1/16 unit, the view from x = -2) of f(x).
template <typename F>
double PixelMean(int px, F f) {
  double sum = 0;
  const int n = 200;
  for (int k = 0; k < n; ++k) sum += f(-2 + (px + (k + 0.5) / n) / 16);
  return sum / n;
}

double ColumnAlpha(const Image& img, int px) {
  double sum = 0;
  for (int y = 0; y < img.height; ++y) sum += img.At(px, y)[3];
  return sum / img.height;
}

// A square x in [-1.5, -1] moving 2 to the right over the shutter: the
// coverage at x is the time the square spends over it.
double SweptCoverage(double x) {
  const double t0 = std::clamp((x + 1) / 2, 0.0, 1.0), t1 = std::clamp((x + 1.5) / 2, 0.0, 1.0);
  return t1 - t0;
}

std::string MotionView() {
  return "Format 64 16 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -2 2 -0.5 0.5\n"
         "PixelSamples 8 8\nPixelFilter \"box\" 1 1\nShutter 0 1\n";
}

void ExpectSweptRamp(const Image& img, const std::string& what, double (*coverage)(double) = SweptCoverage) {
  double worst = 0;
  for (int px = 0; px < 64; ++px) worst = std::max(worst, std::abs(ColumnAlpha(img, px) - PixelMean(px, coverage)));
  EXPECT_LT(worst, 0.02) << what;
  // The ramp's plateau: from x = -1 to -0.5 the square covers it a quarter of the time.
  EXPECT_NEAR(ColumnAlpha(img, 22), 0.25, 0.02) << what;
}

TEST(Hider, TransformMotionBlurGivesTheSweptCoverageRamp) {
  const std::string rib = MotionView() + "WorldBegin\nSurface \"constant\"\nTranslate 0 0 2\n" +
                          "MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 2 0 0\nMotionEnd\n" +
                          "Polygon \"P\" [-1.5 -1 0  -1 -1 0  -1 1 0  -1.5 1 0]\nWorldEnd\n";
  Rendered one = RenderRib(rib, 1), two = RenderRib(rib, 2);
  ASSERT_TRUE(one.error.empty()) << one.error;
  ASSERT_TRUE(two.error.empty()) << two.error;
  ExpectSweptRamp(one.image, "transform");
  EXPECT_EQ(one.image.pixels, two.image.pixels);  // the same for any thread count
  // A crop renders the full image's pixels (times are seeded by the pixel).
  Rendered crop = RenderRib("CropWindow 0.25 0.75 0.5 1\n" + rib);
  ASSERT_TRUE(crop.error.empty()) << crop.error;
  ASSERT_EQ(crop.image.width, 32);
  ASSERT_EQ(crop.image.height, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 32; ++x) ASSERT_EQ(crop.image.At(x, y)[3], one.image.At(x + 16, y + 8)[3]) << x << " " << y;
  // Shutter 0 0 (the default): the square at its first position, sharp.
  Rendered still = RenderRib(std::string(rib).replace(rib.find("Shutter 0 1"), 11, "Shutter 0 0"));
  ASSERT_TRUE(still.error.empty()) << still.error;
  EXPECT_NEAR(ColumnAlpha(still.image, 9), 1, 1e-6);   // x in [-1.44, -1.375]
  EXPECT_NEAR(ColumnAlpha(still.image, 20), 0, 1e-6);
}

TEST(Hider, CameraMotionBlurMovesEverything) {
  // The camera moves 2 to the right: the square x in [0.5, 1] sweeps to [-1.5, -1].
  const std::string rib = MotionView() + "MotionBegin [0 1]\nTranslate 0 0 0\nTranslate -2 0 0\nMotionEnd\n" +
                          "WorldBegin\nSurface \"constant\"\nTransformBegin\nIdentity\nTransformEnd\n" +
                          "Polygon \"P\" [0.5 -1 2  1 -1 2  1 1 2  0.5 1 2]\nWorldEnd\n";
  Rendered r = RenderRib(rib);
  ASSERT_TRUE(r.error.empty()) << r.error;
  ExpectSweptRamp(r.image, "camera", [](double x) {
    return std::clamp((1 - x) / 2, 0.0, 1.0) - std::clamp((0.5 - x) / 2, 0.0, 1.0);
  });
}

TEST(Hider, DeformationMotionBlurGivesTheSweptCoverageRamp) {
  const std::string rib = MotionView() + "WorldBegin\nSurface \"constant\"\nMotionBegin [0 1]\n" +
                          "Polygon \"P\" [-1.5 -1 2  -1 -1 2  -1 1 2  -1.5 1 2]\n"
                          "Polygon \"P\" [0.5 -1 2  1 -1 2  1 1 2  0.5 1 2]\nMotionEnd\nWorldEnd\n";
  Rendered r = RenderRib(rib);
  ASSERT_TRUE(r.error.empty()) << r.error;
  ExpectSweptRamp(r.image, "deformation");
}

// The fraction of the unit disk with x below a.
double DiskBelow(double a) {
  a = std::clamp(a, -1.0, 1.0);
  return (a * std::sqrt(1 - a * a) + std::asin(a) + kPi / 2) / kPi;
}

TEST(Hider, DepthOfFieldSpreadsAnEdgeOverTheCircleOfConfusion) {
  // fov 90: screen x = camera x / z over [-1, 1], 32 pixels a unit. A
  // half-plane x >= 0 at depth z, focused at 2: the lens radius is
  // focallength / (2 fstop) = 0.5, the circle of confusion 0.5 |1/2 - 1/z|.
  auto render = [](double z) {
    const std::string zs = std::to_string(z);
    return RenderRib("Format 64 16 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" 90\n"
                     "ScreenWindow -1 1 -0.25 0.25\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\n"
                     "DepthOfField 1 1 2\nWorldBegin\nSurface \"constant\"\nPolygon \"P\" [0 -20 " + zs + "  20 -20 " +
                     zs + "  20 20 " + zs + "  0 20 " + zs + "]\nWorldEnd\n");
  };
  Rendered sharp = render(2);
  ASSERT_TRUE(sharp.error.empty()) << sharp.error;
  EXPECT_NEAR(ColumnAlpha(sharp.image, 31), 0, 1e-6);
  EXPECT_NEAR(ColumnAlpha(sharp.image, 32), 1, 1e-6);
  for (double z : {4.0, 1.5}) {
    Rendered r = render(z);
    ASSERT_TRUE(r.error.empty()) << r.error;
    const double coc = 0.5 * std::abs(0.5 - 1 / z);  // screen units
    // Screen x is covered when the edge's image, at coc * (lens x) (its sign
    // flips in front of the focus, which the symmetric disk does not see), lies left of it.
    double worst = 0;
    for (int px = 16; px < 48; ++px) {
      double sum = 0;
      for (int k = 0; k < 100; ++k) sum += DiskBelow((-1 + (px + (k + 0.5) / 100) / 32) / coc);
      worst = std::max(worst, std::abs(ColumnAlpha(r.image, px) - sum / 100));
    }
    EXPECT_LT(worst, 0.02) << z;
    // Blurred over 2 coc: the pixel left of the edge is half covered-ish, beyond the circle nothing.
    EXPECT_GT(ColumnAlpha(r.image, 31), 0.2) << z;
    EXPECT_EQ(ColumnAlpha(r.image, 32 - int(std::ceil(coc * 32)) - 1), 0) << z;
  }
}

struct Frame {
  Image image;
  int64_t grids = 0, occluded = 0;
};

Frame RenderDirect(const std::string& rib, const std::string& out) {
  Renderer renderer(DirectConfig());
  Frame f;
  EXPECT_TRUE(ri::ParseRibString(rib, renderer).ok());
  EXPECT_TRUE(renderer.Result().ok()) << renderer.Result().message();
  if (renderer.Frames().size() != 1) return f;
  f.grids = renderer.Frames()[0].grids, f.occluded = renderer.Frames()[0].occluded;
  auto img = ReadImage(out);
  EXPECT_TRUE(img) << img.message();
  if (img) f.image = std::move(*img);
  return f;
}

TEST(Hider, OcclusionCullingSkipsHiddenGridsAndKeepsTheImage) {
  // The thesis sphere behind a wall with a window: the sphere's grids seen
  // through the window are shaded, the others (and its far half) culled.
  const std::string out = TestDir() + "occl.tif";
  auto rib = [&](int cull, bool sphere = true) {
    return "Format 128 128 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" 40\nPixelSamples 2 2\n"
           "Display \"" + out + "\" \"file\" \"rgbaz\"\nHider \"hidden\" \"int occlusionculling\" [" + std::to_string(cull) +
           "]\nWorldBegin\nLightSource \"distantlight\" 1\nSurface \"plastic\"\n"
           "Polygon \"P\" [-5 -5 3  -0.1 -5 3  -0.1 5 3  -5 5 3]\nPolygon \"P\" [0.1 -5 3  5 -5 3  5 5 3  0.1 5 3]\n"
           + std::string(sphere ? "Translate 0 0 6\nSphere 1.5 -1.5 1.5 360\n" : "") + "WorldEnd\n";
  };
  Frame walls = RenderDirect(rib(1, false), out);
  Frame on = RenderDirect(rib(1), out), off = RenderDirect(rib(0), out);
  ASSERT_EQ(on.image.pixels.size(), size_t(128 * 128 * 5));
  EXPECT_EQ(on.image.pixels, off.image.pixels);
  EXPECT_EQ(off.occluded, 0);
  EXPECT_GT(on.occluded, 0);
  // The window (a strip a fifteenth of the sphere wide) shows none of its far half.
  const int64_t sphereOn = on.grids - walls.grids, sphereOff = off.grids - walls.grids;
  EXPECT_LT(sphereOn, sphereOff / 3) << sphereOn << " of " << sphereOff;
  EXPECT_GT(sphereOn, 0);
  EXPECT_GE(on.grids + on.occluded, off.grids);  // every bucket's culled grid counted
  // Some of the sphere shows through the window.
  EXPECT_LT(on.image.At(64, 64)[4], 6);
}

}  // namespace
}  // namespace shl::reyes
