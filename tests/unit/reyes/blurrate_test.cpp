// GeometricApproximation "motionfactor" / "focusfactor" (blurrate.h): a
// primitive that blurs dices coarser by the closed-form factor, covers the
// same pixels, and renders as before when the factors are off (0, the
// default).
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

TEST(BlurRate, FactorsOffOrWithoutBlurChangeNothing) {
  // The default is factor 1, and a factor without a shutter that opens,
  // or without depth of field, renders the same bits as factor 0.
  const Rendered plain = RenderRib(Scene("Shutter 0 1\n", "", kMotion));
  const Rendered one = RenderRib(Scene("Shutter 0 1\n", "GeometricApproximation \"motionfactor\" 1\n", kMotion));
  ASSERT_EQ(plain.error, "");
  EXPECT_EQ(plain.image.pixels, one.image.pixels);
  const Rendered still = RenderRib(Scene("", "", ""));
  const Rendered stillFactors =
      RenderRib(Scene("", "GeometricApproximation \"motionfactor\" 0\nGeometricApproximation \"focusfactor\" 0\n", kMotion));
  ASSERT_EQ(still.error, "");
  EXPECT_EQ(still.image.pixels, stillFactors.image.pixels);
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
