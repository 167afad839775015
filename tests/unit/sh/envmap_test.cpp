#include "shadeops/sh/envmap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "shadeops/sh/irradiance.h"
#include "util/parallel.h"

namespace shl {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("shl_sh_test_" + name)).string();
}

TEST(ShEnvmap, TexelSolidAnglesSumToFourPi) {
  double sum = 0;
  for (int y = 0; y < 50; ++y) sum += 100 * LatLongTexelSolidAngle(y, 100, 50);
  EXPECT_NEAR(sum, 4 * kPi, 1e-12);
  // Row 0 touches +z, column 0 starts at phi = 0 (+x).
  EXPECT_NEAR(LatLongDirection(0, 0, 100, 50).z, 1.0, 1e-15);
  const DVec3 eq = LatLongDirection(0, 25, 100, 50);
  EXPECT_NEAR(eq.x, 1.0, 1e-15);
  EXPECT_NEAR(LatLongDirection(25, 25, 100, 50).y, 1.0, 1e-15);
  // Blender's layout: centre column faces +x, a quarter of the width faces +y.
  EXPECT_NEAR(LatLongDirection(50, 25, 100, 50, LatLongLayout::Blender).x, 1.0, 1e-15);
  EXPECT_NEAR(LatLongDirection(25, 25, 100, 50, LatLongLayout::Blender).y, 1.0, 1e-15);
  EXPECT_NEAR(LatLongDirection(75, 25, 100, 50, LatLongLayout::Blender).y, -1.0, 1e-15);
  EXPECT_NEAR(LatLongDirection(10, 0, 100, 50, LatLongLayout::Blender).z, 1.0, 1e-15);
  EXPECT_FALSE(ParseLatLongLayout("cube").has_value());
}

// Rendering and projecting in the same layout round-trips, and a map made in
// Blender's layout read as such gives the same coefficients as the thesis one.
TEST(ShEnvmap, LayoutsRoundTrip) {
  std::vector<Vec3> c(9, Vec3(0.f));
  c[0] = Vec3(1.f);
  c[1] = Vec3(0.3f);  // y-dependent: the layouts differ by a mirror in y
  c[3] = Vec3(-0.4f);
  c[4] = Vec3(0.2f);
  const ShRgb truth{3, c};
  auto blender = RenderLatLong(truth, 128, LatLongLayout::Blender);
  auto thesisMap = RenderLatLong(truth, 128);
  ASSERT_TRUE(blender.has_value() && thesisMap.has_value());
  EXPECT_NE(blender->pixels, thesisMap->pixels);
  auto back = ProjectLatLong(*blender, 3, ShWindow::None, "b", LatLongLayout::Blender);
  ASSERT_TRUE(back.has_value());
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(back->coefficients[i].x, c[i].x, 2e-3) << i;
}

// A band-limited RGB map written as EXR via WriteImage, read back and
// projected: the coefficients come back (EXR stores half floats).
TEST(ShEnvmap, ProjectsSyntheticExr) {
  std::vector<Vec3> c(9, Vec3(0.f));
  c[0] = Vec3(2.0f, 1.5f, 1.0f);
  c[2] = Vec3(0.5f, 0.2f, -0.3f);
  c[3] = Vec3(-0.2f, 0.1f, 0.0f);
  c[4] = Vec3(0.1f, 0.0f, 0.2f);
  c[8] = Vec3(0.0f, -0.15f, 0.05f);
  const ShRgb truth{3, c};
  auto image = RenderLatLong(truth, 256);
  ASSERT_TRUE(image.has_value());
  const std::string path = TempPath("env.exr");
  ASSERT_TRUE(WriteImage(path, *image).ok());
  auto sh = ProjectLatLongFile(path, 4);
  ASSERT_TRUE(sh.has_value()) << sh.message();
  ASSERT_EQ(sh->coefficients.size(), 16u);
  for (int i = 0; i < 16; ++i) {
    const Vec3 want = i < 9 ? c[i] : Vec3(0.f);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(sh->coefficients[i][ch], want[ch], 3e-3) << i;
  }
  // Irradiance image of a constant environment is pi * L everywhere.
  ShRgb constant{1, {Vec3(2 * std::sqrt(float(kPi)))}};  // L = 1 radiance
  ShConvolveIrradiance(1, &constant.coefficients[0].x, &constant.coefficients[0].x, 3);
  auto irr = RenderLatLong(constant, 16);
  ASSERT_TRUE(irr.has_value());
  for (float v : irr->pixels) EXPECT_NEAR(v, kPi, 1e-5);
  std::filesystem::remove(path);
}

// Partial sums are per fixed block of rows, so the thread count cannot
// change a single bit of the result.
TEST(ShEnvmap, ProjectionIndependentOfThreadCount) {
  Image map(200, 100, 3);
  for (size_t i = 0; i < map.pixels.size(); ++i) map.pixels[i] = float((i * 7919) % 101) / 17.f;
  Expected<ShRgb> one = Error{""}, all = Error{""};
  {
    ThreadLimit limit(1);
    one = ProjectLatLong(map, 5);
  }
  all = ProjectLatLong(map, 5);
  ASSERT_TRUE(one.has_value() && all.has_value());
  EXPECT_EQ(one->coefficients, all->coefficients);
}

TEST(ShEnvmap, RejectsBadMaps) {
  Image square(64, 64, 3, 1.f);
  auto r = ProjectLatLong(square, 3, ShWindow::None, "sq.exr");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.message().find("sq.exr"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("not a lat-long"), std::string::npos) << r.message();

  Image nan(8, 4, 3, 1.f);
  nan.At(5, 2)[1] = std::nanf("");
  auto n = ProjectLatLong(nan, 3);
  ASSERT_FALSE(n.has_value());
  EXPECT_NE(n.message().find("(5, 2)"), std::string::npos) << n.message();

  EXPECT_FALSE(ProjectLatLong(Image(8, 4, 3, 1.f), 0).has_value());
  auto missing = ProjectLatLongFile(TempPath("does-not-exist.exr"), 3);
  ASSERT_FALSE(missing.has_value());
  EXPECT_NE(missing.message().find("does-not-exist.exr"), std::string::npos);

  const std::string junk = TempPath("junk.exr");
  std::ofstream(junk) << "this is not an image";
  EXPECT_FALSE(ProjectLatLongFile(junk, 3).has_value());
  std::filesystem::remove(junk);

  EXPECT_FALSE(RenderLatLong(ShRgb{2, std::vector<Vec3>(3)}, 16).has_value());
  EXPECT_FALSE(RenderLatLong(ShRgb{1, std::vector<Vec3>(1)}, 15).has_value());
  // A grey (one channel) map is accepted and projects to equal RGB.
  auto grey = ProjectLatLong(Image(16, 8, 1, 1.f), 2);
  ASSERT_TRUE(grey.has_value());
  EXPECT_NEAR(grey->coefficients[0].x, 2 * std::sqrt(kPi), 1e-5);
  EXPECT_EQ(grey->coefficients[0].x, grey->coefficients[0].z);
}

// Of several bad pixels, the first in reading order (row 0 at the top) is
// named, whatever the thread count.
TEST(ShEnvmap, NamesTheFirstNonFinitePixel) {
  Image map(64, 32, 3, 1.f);
  map.At(2, 20)[0] = INFINITY;
  map.At(9, 3)[2] = -INFINITY;
  map.At(5, 3)[1] = std::nanf("");
  for (int threads : {1, 2}) {
    ThreadLimit limit(threads);
    auto r = ProjectLatLong(map, 2, ShWindow::None, "bad.exr");
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.message(), "bad.exr: pixel (5, 3) is not finite");
  }
}

// Values near the float maximum: the double sums are fine, their float
// coefficients are not. An error naming the map, never inf in a file.
TEST(ShEnvmap, ResultsBeyondFloatRangeAreErrors) {
  auto big = ProjectLatLong(Image(16, 8, 3, 3e38f), 3, ShWindow::None, "big.exr");
  ASSERT_FALSE(big.has_value());
  EXPECT_EQ(big.message().rfind("big.exr: the map's values are too large: SH coefficient 0 (r) is 1.06", 0), 0u)
      << big.message();

  // 5e37 projects (L00 = 2 sqrt(pi) 5e37), but its irradiance (pi L00) does not fit.
  auto bright = ProjectLatLong(Image(16, 8, 3, 5e37f), 3, ShWindow::None, "bright.exr");
  ASSERT_TRUE(bright.has_value()) << bright.message();
  EXPECT_NEAR(bright->coefficients[0].x / 5e37, 2 * std::sqrt(kPi), 1e-5);
  auto irr = ShIrradianceRgb(*bright, "bright.exr");
  ASSERT_FALSE(irr.has_value());
  EXPECT_EQ(irr.message().rfind("bright.exr: the irradiance is too large: SH coefficient 0 (r) is 5.5", 0), 0u)
      << irr.message();
  auto dim = ShIrradianceRgb(*ProjectLatLong(Image(16, 8, 3, 1.f), 3), "dim.exr");
  ASSERT_TRUE(dim.has_value());
  EXPECT_NEAR(dim->coefficients[0].y, kPi * 2 * std::sqrt(kPi), 1e-4);

  // Coefficients that each fit but whose sum at the top row does not.
  ShRgb ring{3, std::vector<Vec3>(9, Vec3(0.f))};
  ring.coefficients[0] = ring.coefficients[2] = ring.coefficients[6] = Vec3(3e38f);
  auto image = RenderLatLong(ring, 16, LatLongLayout::Thesis, "ring");
  ASSERT_FALSE(image.has_value());
  EXPECT_EQ(image.message().rfind("ring: texel (0, 0) is 4.", 0), 0u) << image.message();
  EXPECT_NE(image.message().find(", beyond the float range"), std::string::npos) << image.message();
}

}  // namespace
}  // namespace shl
