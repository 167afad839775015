// GeometricApproximation "motionfactor" / "focusfactor" (blurrate.h): a
// primitive that blurs dices coarser by the closed-form factor, covers the
// same pixels, and renders as without them when nothing blurs (the
// factors are 1 by default, as in Aqsis; 0 turns them off).
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

// 64 x 64 pixels over [-2, 2]^2 (16 pixels a unit), orthographic, box
// filter; a constant square 1 unit (16 pixels) a side.
std::string Scene(const std::string& options, const std::string& attributes, const std::string& motion) {
  return "Format 64 64 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -2 2 -2 2\n"
         "PixelSamples 4 4\nPixelFilter \"box\" 1 1\n" + options +
         "WorldBegin\nSurface \"constant\"\n" + attributes + "Translate 0 0 5\n" + motion +
         "Polygon \"P\" [-1.5 -0.5 0  -0.5 -0.5 0  -0.5 0.5 0  -1.5 0.5 0]\nWorldEnd\n";
}

double MeanAlpha(const Image& img) {
  double sum = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) sum += img.At(x, y)[3];
  return sum / (img.width * img.height);
}

// Moved 2 units (32 pixels) to the right over the shutter.
const std::string kMotion = "MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 2 0 0\nMotionEnd\n";

TEST(BlurRate, AMovingSquareDicesCoarserByItsTravel) {
  FrameReport off, on;
  const Rendered a = RenderRib(Scene("Shutter 0 1\n", "GeometricApproximation \"motionfactor\" 0\n", kMotion), 0, nullptr, &off);
  // The default is 1, as Aqsis'.
  const Rendered b = RenderRib(Scene("Shutter 0 1\n", "", kMotion), 0, nullptr, &on);
  ASSERT_EQ(a.error, "");
  ASSERT_EQ(b.error, "");
  // Every corner travels 32 pixels: the shading rate is 0.0833 * 32 = 2.67
  // times larger, micropolygons that much larger in area.
  const double factor = 0.0833 * 32;
  EXPECT_NEAR(double(off.micropolygons) / double(on.micropolygons), factor, 0.35 * factor)
      << off.micropolygons << " and " << on.micropolygons << " micropolygons";
  // The same coverage: 256 square pixels of square over 4096 pixels.
  EXPECT_NEAR(MeanAlpha(a.image), 256.0 / 4096, 0.002);
  EXPECT_NEAR(MeanAlpha(b.image), 256.0 / 4096, 0.002);
}

TEST(BlurRate, FactorsChangeNothingWithoutBlur) {
  const std::string off = "GeometricApproximation \"motionfactor\" 0\nGeometricApproximation \"focusfactor\" 0\n";
  const std::string on = "GeometricApproximation \"motionfactor\" 4\nGeometricApproximation \"focusfactor\" 4\n";
  // Motion keys but a shutter that does not open: factor 4 and factor 0
  // render the same bits and micropolygons.
  FrameReport a, b;
  const Rendered closedOff = RenderRib(Scene("", off, kMotion), 0, nullptr, &a);
  const Rendered closedOn = RenderRib(Scene("", on, kMotion), 0, nullptr, &b);
  ASSERT_EQ(closedOff.error, "");
  ASSERT_EQ(closedOn.error, "");
  EXPECT_EQ(closedOff.image.pixels, closedOn.image.pixels);
  EXPECT_EQ(a.micropolygons, b.micropolygons);
  // An open shutter but nothing moving: the same.
  FrameReport c, d;
  const Rendered stillOff = RenderRib(Scene("Shutter 0 1\n", off, ""), 0, nullptr, &c);
  const Rendered stillOn = RenderRib(Scene("Shutter 0 1\n", on, ""), 0, nullptr, &d);
  ASSERT_EQ(stillOff.error, "");
  EXPECT_EQ(stillOff.image.pixels, stillOn.image.pixels);
  EXPECT_EQ(c.micropolygons, d.micropolygons);
  // Under blur the default is factor 1: the same bits as an explicit 1.
  const Rendered plain = RenderRib(Scene("Shutter 0 1\n", "", kMotion));
  const Rendered one = RenderRib(Scene("Shutter 0 1\n", "GeometricApproximation \"motionfactor\" 1\n", kMotion));
  ASSERT_EQ(plain.error, "");
  EXPECT_EQ(plain.image.pixels, one.image.pixels);
}

TEST(BlurRate, TravelCountsOnlyTheShutterTheKeysSpan) {
  // Keys over [0, 0.5] in a shutter [0, 1]: the square travels its 32
  // pixels in the first half and holds still after, so it dices as a
  // square moving 32 pixels over the whole shutter, not 64.
  FrameReport half, whole;
  const Rendered a = RenderRib(
      Scene("Shutter 0 1\n", "", "MotionBegin [0 0.5]\nTranslate 0 0 0\nTranslate 2 0 0\nMotionEnd\n"), 0, nullptr, &half);
  const Rendered b = RenderRib(Scene("Shutter 0 1\n", "", kMotion), 0, nullptr, &whole);
  ASSERT_EQ(a.error, "");
  ASSERT_EQ(b.error, "");
  EXPECT_NEAR(double(half.micropolygons) / double(whole.micropolygons), 1.0, 0.2)
      << half.micropolygons << " and " << whole.micropolygons << " micropolygons";
}

TEST(BlurRate, AnOutOfFocusSquareDicesCoarserByItsCircleOfConfusion) {
  // Perspective (depth of field needs it): fov 90 at 64 pixels, 32 pixels
  // a unit at depth 1. A square 4 units wide at depth 5 (25.6 pixels)
  // focused at 1/1.2: its circle of confusion's radius is focal *
  // focallength / (2 fstop) * (1.2 - 1/5) * 32 = 16 pixels.
  const auto scene = [&](const std::string& attributes) {
    return "Format 64 64 1\nPixelSamples 4 4\nProjection \"perspective\" \"fov\" 90\nDepthOfField 0.5 0.5 " +
           std::to_string(1 / 1.2) + "\nWorldBegin\nSurface \"constant\"\n" + attributes +
           "Translate 0 0 5\nPolygon \"P\" [-2 -2 0  2 -2 0  2 2 0  -2 2 0]\nWorldEnd\n";
  };
  FrameReport off, on;
  const Rendered a = RenderRib(scene("GeometricApproximation \"focusfactor\" 0\n"), 0, nullptr, &off);
  const Rendered b = RenderRib(scene(""), 0, nullptr, &on);  // default 1
  ASSERT_EQ(a.error, "");
  ASSERT_EQ(b.error, "");
  const double coc = 1 * 0.5 / (2 * 0.5) * (1.2 - 1.0 / 5) * 32;
  const double factor = 0.025 * coc * coc;  // 6.4
  EXPECT_NEAR(double(off.micropolygons) / double(on.micropolygons), factor, 0.35 * factor)
      << off.micropolygons << " and " << on.micropolygons << " micropolygons";
  // The blur stays inside the image (12.8 + 16 pixels from its centre):
  // the alpha of either sums to the square's area on screen.
  EXPECT_NEAR(MeanAlpha(a.image) * 4096, 25.6 * 25.6, 0.03 * 25.6 * 25.6);
  EXPECT_NEAR(MeanAlpha(b.image) * 4096, 25.6 * 25.6, 0.03 * 25.6 * 25.6);
}

}  // namespace
}  // namespace shl::reyes
