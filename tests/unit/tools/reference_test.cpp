// shref (the path-traced reference) and shdiff (the comparison) on scenes
// with closed-form answers: a plane under a uniform sky has irradiance pi
// everywhere; under a distant light, 1 in the open and 0 in the shadow of a
// square whose shadow has a known outline; under a map with a bright patch,
// the brute-force sum over texels; shdiff's figures on images built here.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/unit/tools/toolrun.h"
#include "util/imageio.h"
#include "util/math.h"

namespace shl {
namespace {

const std::string& Dir() {
  static const std::string d = tooltest::ProcessScratchDir("shl-reference");
  return d;
}
tooltest::Outcome Exec(const std::string& tool, const std::string& args) {
  return tooltest::RunIn(Dir(), std::string(SHL_BINARY_DIR) + "/tools/" + tool + "/" + tool, args);
}

class Reference : public testing::Test {
 protected:
  static void TearDownTestSuite() { std::filesystem::remove_all(Dir()); }
};

// A 20 x 20 plane at y = 0 facing +y, and a 2 x 2 square at y = 1 above
// the origin (its shadow under a light straight above: |x|, |z| < 1).
void WriteScene() {
  std::ofstream(Dir() + "plane.obj") << "v -10 0 -10\nv 10 0 -10\nv 10 0 10\nv -10 0 10\nvn 0 1 0\n"
                                        "f 1//1 3//1 2//1\nf 1//1 4//1 3//1\n";
  std::ofstream(Dir() + "square.obj") << "v -1 1 -1\nv 1 1 -1\nv 1 1 1\nv -1 1 1\nvn 0 1 0\n"
                                         "f 1//1 3//1 2//1\nf 1//1 4//1 3//1\n";
}

// A camera straight down at the origin from y = 10: fov 60 over 40 pixels
// spans +-10 tan(30) = +-5.77 units, 0.289 units a pixel.
const std::string kTopView = " --look-from 0,10,0 --look-at 0,0,0 --up 0,0,-1 --fov 60 --resolution 40x40";

TEST_F(Reference, UniformSkyGivesPiOnAnOpenPlane) {
  WriteScene();
  Image sky(64, 32, 3, 1.f);
  ASSERT_TRUE(bool(WriteImage(Dir() + "white.exr", sky)));
  for (const char* mode : {"direct", "unshadowed", "ao"}) {
    const auto r = Exec("shref", "-q plane.obj -o white_" + std::string(mode) + ".exr --env white.exr --map-up y -n 256 --mode " +
                                     mode + kTopView);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto img = ReadImage(Dir() + "white_" + mode + ".exr");
    ASSERT_TRUE(bool(img));
    double worst = 0, mean = 0;
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 40; ++x) {
        ASSERT_EQ(img->At(x, y)[3], 1.f);
        mean += img->At(x, y)[0] / 1600.0;
        for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(img->At(x, y)[k] - kPi));
      }
    // Unbiased: the mean of 1600 pixels is pi; each pixel is pi up to the
    // Monte Carlo noise of 256 samples (the map strategy's samples weigh
    // cos / mixture pdf, which is not constant).
    EXPECT_NEAR(mean, kPi, 0.005 * kPi) << mode;
    EXPECT_LT(worst, 0.08 * kPi) << mode;
  }
}

TEST_F(Reference, DistantLightCastsTheSquaresShadow) {
  WriteScene();
  const auto r = Exec("shref", "-q plane.obj square.obj -o sun.exr --light dir:0,1,0:2 -n 1" + kTopView);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto img = ReadImage(Dir() + "sun.exr");
  ASSERT_TRUE(bool(img));
  // The square hides the plane's pixels under it from the camera; it is lit
  // itself (E = 2). Its outline at y = 1 is 9 units away: +-1 unit is
  // +-1/(9 tan 30) of the half-width, 3.85 pixels either side of the centre.
  int lit = 0, square = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) {
      const double px = (x + 0.5 - 20) / 20 * 9 * std::tan(kPi / 6);  // world x on the square's plane
      const double pz = (y + 0.5 - 20) / 20 * 9 * std::tan(kPi / 6);
      const bool onSquare = std::abs(px) < 1 && std::abs(pz) < 1;
      const float e = img->At(x, y)[0];
      ASSERT_NEAR(e, 2.f, 1e-4f) << x << "," << y;  // everything seen from above is lit
      square += onSquare, lit += e > 1;
    }
  EXPECT_EQ(lit, 1600);
  EXPECT_EQ(square, 64);  // 8 x 8 pixels: the expected outline, for the next test
  // Light at 45 degrees: the shadow moves 1 unit along -x, out from under the
  // square and onto the visible plane.
  const auto slanted = Exec("shref", "-q plane.obj square.obj -o slant.exr --light dir:1,1,0:1 -n 1" + kTopView);
  ASSERT_EQ(slanted.code, 0) << slanted.err;
  const auto s = ReadImage(Dir() + "slant.exr");
  ASSERT_TRUE(bool(s));
  int shadowed = 0, expected = 0, wrong = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) {
      const double sx = (x + 0.5 - 20) / 20 * 9 * std::tan(kPi / 6), sz = (y + 0.5 - 20) / 20 * 9 * std::tan(kPi / 6);
      if (std::abs(sx) < 1 && std::abs(sz) < 1) continue;  // the square itself
      const double gx = (x + 0.5 - 20) / 20 * 10 * std::tan(kPi / 6), gz = (y + 0.5 - 20) / 20 * 10 * std::tan(kPi / 6);
      const bool inShadow = gx > -2 && gx < 0 && std::abs(gz) < 1;  // the square moved by -1 in x
      const float e = s->At(x, y)[0];
      const float want = inShadow ? 0.f : float(std::cos(kPi / 4));
      shadowed += e < 0.1f, expected += inShadow;
      wrong += std::abs(e - want) > 1e-4f;
    }
  EXPECT_GT(expected, 10);
  // Pixels whose centre lies within float rounding of the outline may go either way.
  EXPECT_LE(wrong, 2) << shadowed << " shadowed, " << expected << " expected";
}

TEST_F(Reference, BrightPatchMatchesTheBruteForceSum) {
  WriteScene();
  // A dim sky with a sun: 4 x 2 texels of 500 at 45 degrees elevation.
  const int w = 64, h = 32;
  Image map(w, h, 3, 0.f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < 3; ++k) map.At(x, y)[k] = 0.2f + 0.1f * k + 0.3f * float(y) / h;
  for (int y = 7; y < 9; ++y)
    for (int x = 20; x < 24; ++x)
      for (int k = 0; k < 3; ++k) map.At(x, y)[k] = 500.f;
  ASSERT_TRUE(bool(WriteImage(Dir() + "sunmap.exr", map)));
  // Brute force for the normal +y (map +z with --map-up y): sum of L cos(theta) dOmega,
  // each texel split finely so the sum is the piecewise-constant integral.
  double want[3] = {0, 0, 0};
  const int sub = 16;
  for (int y = 0; y < h; ++y)
    for (int s = 0; s < sub; ++s) {
      const double t0 = kPi * (y + double(s) / sub) / h, t1 = kPi * (y + double(s + 1) / sub) / h;
      // integral over the sub-row of cos(theta) sin(theta) dtheta, times dphi per texel
      const double band = 0.5 * (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0));
      if (t0 >= kPi / 2) continue;
      for (int x = 0; x < w; ++x)
        for (int k = 0; k < 3; ++k) want[k] += map.At(x, y)[k] * band * (2 * kPi / w);
    }
  const auto r = Exec("shref", "-q plane.obj -o patch.exr --env sunmap.exr --map-up y -n 1024 --mode unshadowed" + kTopView);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto img = ReadImage(Dir() + "patch.exr");
  ASSERT_TRUE(bool(img));
  double mean[3] = {0, 0, 0}, worst = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x)
      for (int k = 0; k < 3; ++k) {
        mean[k] += img->At(x, y)[k] / 1600.0;
        worst = std::max(worst, std::abs(img->At(x, y)[k] / want[k] - 1));
      }
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mean[k] / want[k], 1, 0.005) << "channel " << k << " want " << want[k];
  EXPECT_LT(worst, 0.05);
  // The sun at 45 degrees gives most of it: the map is not uniform.
  EXPECT_GT(want[0], 3 * 0.35 * kPi);
}

// examples/bunny's camera.rib and the tools' camera options are one camera:
// shrender's render of the scene (its archives as committed, the geometry
// swapped for an octahedron "bunny" on a plane) and shref's view of the same
// meshes with --look-from 0,8,30 --look-at 0,4,0 --fov 40 cover the same
// pixels, up to the pixels an edge crosses.
TEST_F(Reference, ExampleCameraRibAndToolOptionsSeeTheSamePixels) {
  namespace fs = std::filesystem;
  WriteScene();
  const std::string scene = Dir() + "bunny/";
  fs::create_directories(scene + "lights");
  fs::create_directories(scene + "geometry");
  const std::string src = std::string(SHL_SOURCE_DIR) + "/examples/bunny/";
  for (const char* f : {"scene.rib", "camera.rib", "world.rib", "lights/sun.rib", "lights/sky.rib"})
    fs::copy_file(src + f, scene + f, fs::copy_options::overwrite_existing);
  std::ofstream(Dir() + "octa.obj") << "v 4 4 0\nv -4 4 0\nv 0 8 0\nv 0 0 0\nv 0 4 4\nv 0 4 -4\n"
                                       "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n";
  ASSERT_EQ(Exec("meshrefine", "-q octa.obj --triangles 8 -o bunny/geometry/bunny.rib").code, 0);
  ASSERT_EQ(Exec("meshrefine", "-q plane.obj --triangles 2 -o bunny/geometry/ground.rib").code, 0);
  const auto rib = Exec("shrender", "-q --res 64x48 --display-override rib.exr bunny/scene.rib");
  ASSERT_EQ(rib.code, 0) << rib.err;
  EXPECT_EQ(rib.err, "");
  const auto tool = Exec("shref", "-q octa.obj plane.obj -o tool.exr --light dir:0,1,0 -n 1 --look-from 0,8,30 "
                                  "--look-at 0,4,0 --up 0,1,0 --fov 40 --resolution 64x48");
  ASSERT_EQ(tool.code, 0) << tool.err;
  const auto a = ReadImage(Dir() + "rib.exr"), b = ReadImage(Dir() + "tool.exr");
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->width, 64);
  ASSERT_EQ(a->height, 48);
  ASSERT_EQ(a->channels, 4);
  int covered = 0, differ = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      const bool inRib = a->At(x, y)[3] > 0.5f, inTool = b->At(x, y)[3] > 0.5f;
      covered += inTool, differ += inRib != inTool;
    }
  EXPECT_GT(covered, 600);  // the plane's near half and the octahedron
  EXPECT_LT(covered, 64 * 48 - 200);  // and sky above the plane's far edge
  EXPECT_LE(differ, 64 * 48 / 100) << differ << " pixels differ in coverage";
}

TEST_F(Reference, ShdiffFigures) {
  // b: 10 x 10 of 1.0 (alpha 1) except a background corner (alpha 0);
  // a: b + 0.125 on one pixel, + 5 on the background corner (not compared).
  Image a(10, 10, 4, 1.f), b(10, 10, 4, 1.f);
  b.At(0, 0)[3] = 0;
  for (int k = 0; k < 3; ++k) a.At(0, 0)[k] = 6, a.At(4, 5)[k] = 1.125f;  // exact in the EXR's half floats
  ASSERT_TRUE(WriteImage(Dir() + "a.exr", a) && WriteImage(Dir() + "b.exr", b));
  auto r = Exec("shdiff", "a.exr b.exr -o d.exr");
  ASSERT_EQ(r.code, 0) << r.err;
  // 99 pixels x 3 channels, one pixel off by 0.125 in each channel.
  const double rmse = std::sqrt(3 * 0.015625 / 297), relative = std::sqrt(3 * 0.015625 / 297.0);
  char line[160];
  std::snprintf(line, sizeof line, "RMS error = %.6g\n", rmse);
  EXPECT_NE(r.out.find("99 pixels compared"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(line), std::string::npos) << r.out << "\nwanted " << line;
  std::snprintf(line, sizeof line, "Relative RMS error = %.2f%%", 100 * relative);
  EXPECT_NE(r.out.find(line), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("@ (4, 5, R)"), std::string::npos) << r.out;
  const auto d = ReadImage(Dir() + "d.exr");
  ASSERT_TRUE(bool(d));
  EXPECT_EQ(d->At(4, 5)[1], 0.125f);
  EXPECT_EQ(d->At(0, 0)[0], 0.f);
  EXPECT_EQ(d->At(1, 0)[0], 0.f);
  // --all counts the corner; --fail turns the figure into the exit code.
  r = Exec("shdiff", "a.exr b.exr --all");
  EXPECT_NE(r.out.find("100 pixels compared"), std::string::npos) << r.out;
  EXPECT_EQ(Exec("shdiff", "a.exr b.exr --fail 0.01").code, 1);  // 1.26% is above 1%
  EXPECT_EQ(Exec("shdiff", "a.exr b.exr --fail 0.5").code, 0);
  Image small(5, 5, 4, 1.f);
  ASSERT_TRUE(bool(WriteImage(Dir() + "small.exr", small)));
  r = Exec("shdiff", "a.exr small.exr");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("a.exr is 10x10, small.exr is 5x5"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace shl
