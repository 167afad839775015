// shrender as a user runs it: the thesis' listing 2.1, exit codes, one-line
// errors, no output for bad input, standard input, framebuffer displays.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/reyestest.h"
#include "tests/unit/reyes/shrendertest.h"
#include "util/imageio.h"

namespace shl::reyes {
namespace {

namespace fs = std::filesystem;

// Thesis listings 2.1 (sphere.rib), 2.2 (basicLight1.sl), 2.3 (basicSurface.sl)
// from tests/data/thesis.
std::string ThesisScene() { return SceneFromData("listing21", "thesis"); }

TEST(Shrender, RendersThesisListing21) {
  const std::string d = ThesisScene();
  fs::remove(d + "sphere.tif");
  const RunResult r = Exec(d, kShrender + " -q --res 128x128 sphere.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // -q: nothing to say
  EXPECT_EQ(r.out, "");
  auto img = ReadImage(d + "sphere.tif");
  ASSERT_TRUE(img) << img.message();
  ASSERT_EQ(img->width, 128);
  ASSERT_EQ(img->height, 128);
  ASSERT_EQ(img->channels, 4);
  // solar() without an axis lights every point fully: 0.8 * diffuse = 0.8,
  // quantized to 8 bits (204 / 255) with dither.
  EXPECT_NEAR(img->At(64, 64)[0], 0.8, 1.5 / 255);
  EXPECT_NEAR(img->At(64, 64)[3], 1.0, 1e-6);
  EXPECT_EQ(img->At(0, 0)[3], 0.f);
  // The silhouette: a sphere of radius 1 at distance 5 under a 30 degree
  // field of view subtends tan(asin(1/5)) / tan(15 deg) of the half width.
  const double radius = 64 * std::tan(std::asin(0.2)) / std::tan(kPi / 12);
  double covered = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) covered += img->At(x, y)[3];
  EXPECT_NEAR(covered, kPi * radius * radius, 0.01 * kPi * radius * radius);

  const RunResult stats = Exec(d, kShrender + " -q --stats --res 32x32 --display-override s.tif sphere.rib");
  ASSERT_EQ(stats.code, 0) << stats.err;
  // Statistics are a result asked for: on stdout, even with -q.
  EXPECT_EQ(stats.out.rfind("shrender: frame 0: 1 primitives, ", 0), 0u) << stats.out;
  EXPECT_NE(stats.out.find(" micropolygons, "), std::string::npos) << stats.out;
}

TEST(Shrender, OneAndTwoThreadsWriteTheSamePixels) {
  const std::string d = ThesisScene();
  const RunResult a = Exec(d, kShrender + " -q --threads 1 --res 96x64 --display-override t1.tif sphere.rib");
  const RunResult b = Exec(d, kShrender + " -q --threads 2 --res 96x64 --display-override t2.tif sphere.rib");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  auto i1 = ReadImage(d + "t1.tif"), i2 = ReadImage(d + "t2.tif");
  ASSERT_TRUE(i1 && i2);
  EXPECT_EQ(i1->pixels, i2->pixels);
}

TEST(Shrender, BadRibNamesFileLineColumnExitsOneAndWritesNothing) {
  const std::string d = SceneDir("bad");
  std::ofstream(d + "bad.rib") << "Display \"bad.png\" \"png\" \"rgb\"\nWorldBegin\nSphere 1 -1 1 \"foo\" 3\n"
                                  "Sphere 1 -1 1 360\nWorldEnd\n";
  const RunResult r = Exec(d, kShrender + " bad.rib");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("bad.rib:3:15: "), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(d + "bad.png"));
  const RunResult missing = Exec(d, kShrender + " nothere.rib");
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("nothere.rib"), std::string::npos);
}

TEST(Shrender, UsageErrorsExitTwo) {
  const std::string d = SceneDir("usage");
  EXPECT_EQ(Exec(d, kShrender + " --res 10 x.rib").code, 2);
  EXPECT_EQ(Exec(d, kShrender + " --res 0x10 x.rib").code, 2);
  EXPECT_EQ(Exec(d, kShrender + " --crop 0.5 0.2 0 1 x.rib").code, 2);
  EXPECT_EQ(Exec(d, kShrender).code, 2);
  EXPECT_EQ(Exec(d, kShrender + " --help").code, 0);
}

TEST(Shrender, ReadsStandardInputAndWritesFramebufferBesideTheRib) {
  const std::string d = ThesisScene();
  const RunResult r = Exec(d, "cat sphere.rib | " + kShrender + " -q --res 32x32 --display-override stdin.png -");
  ASSERT_EQ(r.code, 0) << r.err;
  auto img = ReadImage(d + "stdin.png");
  ASSERT_TRUE(img) << img.message();
  EXPECT_EQ(img->width, 32);

  const std::string sub = SceneDir("listing21/scenes");
  std::ofstream(sub + "fb.rib") << "Display \"fb\" \"framebuffer\" \"rgb\"\nFormat 16 16 1\nWorldBegin\n"
                                   "Surface \"constant\"\nTranslate 0 0 2\nSphere 1 -1 1 360\nWorldEnd\n";
  fs::remove(sub + "fb.png");
  const RunResult fb = Exec(d, kShrender + " scenes/fb.rib");
  ASSERT_EQ(fb.code, 0) << fb.err;
  EXPECT_TRUE(fs::exists(sub + "fb.png"));
  EXPECT_NE(fb.out.find("scenes/fb.png"), std::string::npos) << fb.out;  // says where, as a summary
}

// A shadow pass and the beauty pass that reads it, in one RIB: the
// override takes the beauty frame's image, and the depth map keeps its name
// (written over by the override, the beauty frame's MakeShadow would fail).
TEST(Shrender, DisplayOverrideLeavesShadowPassDepthMapsInPlace) {
  const std::string d = SceneDir("overrideshadow");
  const std::string world =
      "WorldBegin\nSurface \"constant\"\nTranslate 0 0 3\nSphere 1 -1 1 360\nWorldEnd\n";
  std::ofstream(d + "two.rib") << "FrameBegin 1\nDisplay \"light.z\" \"zfile\" \"z\"\nFormat 16 16 1\n" << world
                               << "FrameEnd\nMakeShadow \"light.z\" \"light.shd\"\n"
                               << "FrameBegin 2\nDisplay \"beauty.tif\" \"file\" \"rgba\"\nFormat 16 16 1\n" << world
                               << "FrameEnd\n";
  fs::remove(d + "light.z");
  const RunResult r = Exec(d, kShrender + " -q --display-override preview.tif two.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d + "light.z"));
  EXPECT_TRUE(fs::exists(d + "light.shd"));
  EXPECT_FALSE(fs::exists(d + "beauty.tif"));
  auto img = ReadImage(d + "preview.tif");
  ASSERT_TRUE(img) << img.message();
  EXPECT_EQ(img->channels, 4);  // the beauty frame's rgba, not the depth
}

// A floor reaching to 1e-4 in front of the eye: its near lattice points
// project to 1e10 pixels, which once set a dicing rate of 1e7 per side (the
// render grew to gigabytes). Measured on screen, the pieces off it are split
// off and culled. Run under a time and memory limit so that a regression
// fails instead of hanging.
TEST(Shrender, AFloorStartingAtTheEyeFinishesInBoundedMemory) {
  const std::string d = SceneDir("floor");
  std::ofstream(d + "floor.rib") << "Display \"floor.tif\" \"file\" \"rgba\"\nQuantize \"rgba\" 0 0 0 0\n"
                                    "Format 16 16 1\nProjection \"perspective\" \"fov\" 40\nTranslate 0 0 5\n"
                                    "WorldBegin\nSurface \"constant\"\n"
                                    "Polygon \"P\" [-1e6 -1 -4.9999  1e6 -1 -4.9999  1e6 -1 1e6  -1e6 -1 1e6]\nWorldEnd\n";
  const RunResult r = Exec(d, "ulimit -v 1000000; timeout 20 " + kShrender + " -q floor.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  auto img = ReadImage(d + "floor.tif");
  ASSERT_TRUE(img) << img.message();
  // The horizon is at the middle row; below it the floor fills every pixel.
  for (int x = 0; x < 16; ++x) {
    EXPECT_EQ(img->At(x, 6)[3], 0.f) << x;
    for (int y = 9; y < 16; ++y) EXPECT_NEAR(img->At(x, y)[3], 1.f, 1e-6) << x << "," << y;
  }
}

// A TIFF display stores what Quantize made: 8-bit samples for the default
// 0..255, 16-bit for 0..65535, floats for "one 0" and whenever depth shares
// the file.
TEST(Shrender, TiffDisplaysStoreTheQuantizedSampleType) {
  const std::string d = SceneDir("quantize");
  struct Case {
    const char* quantize;
    const char* mode;
    int bits;
    bool floatingPoint;
  };
  for (const Case& c : {Case{"", "rgba", 8, false}, Case{"Quantize \"rgba\" 65535 0 65535 0.5\n", "rgba", 16, false},
                        Case{"Quantize \"rgba\" 0 0 0 0\n", "rgba", 32, true}, Case{"", "rgbaz", 32, true}}) {
    std::ofstream(d + "q.rib") << c.quantize << "Display \"q.tif\" \"file\" \"" << c.mode
                               << "\"\nFormat 16 16 1\nWorldBegin\nSurface \"constant\"\nColor 0.3 0.6 0.9\n"
                                  "Translate 0 0 2\nSphere 1 -1 1 360\nWorldEnd\n";
    fs::remove(d + "q.tif");
    const RunResult r = Exec(d, kShrender + " -q q.rib");
    ASSERT_EQ(r.code, 0) << r.err;
    auto info = ReadImageInfo(d + "q.tif");
    ASSERT_TRUE(info) << info.message();
    EXPECT_EQ(info->bitsPerSample, c.bits) << c.quantize << c.mode;
    EXPECT_EQ(info->floatingPoint, c.floatingPoint) << c.quantize << c.mode;
    auto img = ReadImage(d + "q.tif");
    ASSERT_TRUE(img) << img.message();
    // The centre pixel is the constant colour, rounded as Quantize says.
    const float* px = img->At(8, 8);
    const float step = c.bits == 16 ? 1 / 65535.f : 1 / 255.f;
    EXPECT_NEAR(px[0], 0.3f, c.floatingPoint && c.bits == 32 && c.quantize[0] ? 1e-6f : step) << c.mode;
    EXPECT_NEAR(px[2], 0.9f, c.floatingPoint && c.bits == 32 && c.quantize[0] ? 1e-6f : step) << c.mode;
  }
}

}  // namespace
}  // namespace shl::reyes
