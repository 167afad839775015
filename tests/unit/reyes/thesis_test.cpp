// The thesis' listing 2.1 (sphere.rib with basicLight1 and basicSurface of
// listings 2.2 and 2.3, tests/data/thesis/) rendered by shrender as the
// thesis tells its reader to ("prman sphere.rib"): a 512x512 RGBA
// sphere.tif of the unit sphere 5 units in front of a 30 degree camera.
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/reyestest.h"
#include "tests/unit/reyes/shrendertest.h"
#include "util/imageio.h"
#include "util/math.h"

namespace shl::reyes {
namespace {

TEST(Thesis, Listing21RendersTheLitSphere) {
  const std::string d = SceneDir("thesis21");
  std::filesystem::remove(d + "sphere.tif");
  // Display paths are relative to the working directory; the shaders are
  // found (and compiled from .sl) beside the RIB.
  const RunResult r = Exec(d, kShrender + " -q " SHL_SOURCE_DIR "/tests/data/thesis/sphere.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  auto img = ReadImage(d + "sphere.tif");
  ASSERT_TRUE(img) << img.message();
  ASSERT_EQ(img->width, 512);
  ASSERT_EQ(img->height, 512);
  ASSERT_EQ(img->channels, 4);

  // The silhouette of a sphere of radius 1 at distance 5 seen by a camera on
  // its axis is a circle about the image centre whose radius is
  // tan(asin(1/5)) / tan(15 deg) of the half width.
  const double c = 256, radius = 256 * std::tan(std::asin(0.2)) / std::tan(kPi / 12);
  // solar() without an axis lights each point along its normal, so
  // diffuse(Nn) = N.L = 1 and Ci = intensity * Cs * 1 = 0.8 on the whole
  // disc (with Cs = Os = 1), quantized to 8 bits with dither; the colour is
  // premultiplied by the coverage.
  const double q = 1.5 / 255;
  double covered = 0;
  int inside = 0, outside = 0;
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 512; ++x) {
      const float* p = img->At(x, y);
      covered += p[3];
      const double dist = std::hypot(x + 0.5 - c, y + 0.5 - c);
      // Pixels whose filter footprint (the default 2x2 gaussian: 1 pixel
      // from the centre, 1.41 at the corners) lies wholly inside or outside
      // the circle.
      if (dist < radius - 1.5) {
        ++inside;
        ASSERT_NEAR(p[3], 1.0, q) << x << "," << y;
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(p[k], 0.8, q) << x << "," << y;
      } else if (dist > radius + 1.5) {
        ++outside;
        ASSERT_EQ(p[3], 0.f) << x << "," << y;
        ASSERT_EQ(p[0], 0.f) << x << "," << y;
      } else {
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(p[k], 0.8 * p[3], 2 * q) << x << "," << y;  // both quantized
      }
    }
  EXPECT_GT(inside, 115000);  // pi 193.5^2 = 117.6k pixels
  EXPECT_GT(outside, 140000);  // 512^2 - pi 196.5^2 = 140.8k pixels
  // The area of the silhouette in pixels against pi r^2 (r = 195.02 px,
  // 119485 px); the edge pixels' coverage comes from 2x2 samples per pixel.
  EXPECT_NEAR(covered, kPi * radius * radius, 0.002 * kPi * radius * radius);
}

}  // namespace
}  // namespace shl::reyes
