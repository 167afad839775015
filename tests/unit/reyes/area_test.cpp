// Area lights (renderer/reyes/arealight.h): a disk light's irradiance
// against its form factor, a rectangle light's penumbra behind a straight
// edge against the visible fraction of the light, converging with samples,
// and a moving occluder's shadow blurred over the shutter (the ray scene's
// motion blur).
#include <cmath>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>

#include "renderer/reyes/arealight.h"
#include "tests/unit/reyes/raytest.h"
#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

using raytest::DiskFormFactor;
using raytest::WriteShader;

// An orthographic view up the +z axis of a 2 x 2 ground square at world
// z = 0, 9 x 9 pixels, one unjittered sample each: pixel (4 + k, y) sees
// x = 2k/9. `above` is the rest of the world (lights, occluders); its
// light "1" is switched on for the ground.
std::string GroundView(const std::string& surface, const std::string& above) {
  return raytest::GroundView("Attribute \"visibility\" \"int trace\" [1]\n" + above + "\nIlluminate 1 1\n", surface, "");
}

// The ground's irradiance from the lights (cosine at the receiver).
void WriteIrradianceSurface() {
  WriteShader("irradiance",
              "surface irradiance() { color c = 0; normal n = normal(0, 0, 1);\n"
              "  illuminance(P, n, PI / 2) { c += Cl * (normalize(L) . n); }\n  Ci = c; Oi = 1; }\n");
}

TEST(AreaLight, ADiskLightGivesTheIrradianceOfItsFormFactor) {
  WriteIrradianceSurface();
  // Radiance 1/pi per unit area, times the cosine at the light: the mean of
  // Cl over the disk times the surface's cosine sums to the form factor.
  WriteShader("diskemit",
              "light diskemit(float area = 1) {\n"
              "  illuminate(P, N, PI / 2) { Cl = area * (normalize(L) . normalize(N)) / (L . L) / PI; } }\n");
  // Facing the ground (turned over), radius 1 at height 0.8.
  const std::string light =
      "AttributeBegin\nAttribute \"light\" \"nsamples\" [256]\nAreaLightSource \"diskemit\" 1 \"area\" [" +
      std::to_string(std::numbers::pi) + "]\nTranslate 0 0 0.8\nRotate 180 1 0 0\nDisk 0 1 360\nAttributeEnd";
  const Rendered r = RenderRib(GroundView("Surface \"irradiance\"", light));
  ASSERT_EQ(r.error, "");
  double worst = 0;
  for (int k = -4; k <= 4; ++k)
    for (int y = 2; y <= 6; ++y) {
      // Pixel centres are at (2k/9, 2(y - 4)/9).
      const double x = 2.0 * k / 9, yy = 2.0 * (y - 4) / 9;
      const double expected = DiskFormFactor(1, 0.8, std::hypot(x, yy));
      const double got = r.image.At(4 + k, y)[0];
      worst = std::max(worst, std::abs(got - expected));
      EXPECT_NEAR(got, expected, 0.015) << "at x " << x << " y " << yy;
    }
  std::printf("disk light: worst irradiance error %.4f at 256 samples\n", worst);
}

TEST(AreaLight, AHalfOpaqueSheetPassesHalfTheLight) {
  WriteIrradianceSurface();
  WriteShader("diskemit",
              "light diskemit(float area = 1) {\n"
              "  illuminate(P, N, PI / 2) { Cl = area * (normalize(L) . normalize(N)) / (L . L) / PI; } }\n");
  // The disk light of the test above, with a sheet of Opacity 0.5 between
  // it and the ground (hidden from the camera behind the ground): its
  // shader's Oi halves every shadow ray's light, as transmission() would.
  const std::string above =
      "AttributeBegin\nAttribute \"light\" \"nsamples\" [256] \"string shadows\" [\"on\"]\nAreaLightSource \"diskemit\" 1 \"area\" [" +
      std::to_string(std::numbers::pi) + "]\nTranslate 0 0 0.8\nRotate 180 1 0 0\nDisk 0 1 360\nAttributeEnd\n"
      "AttributeBegin\nAttribute \"visibility\" \"int transmission\" [1]\nOpacity [0.5 0.5 0.5]\n"
      "Surface \"constant\"\nPolygon \"P\" [-3 -3 0.4  3 -3 0.4  3 3 0.4  -3 3 0.4]\nAttributeEnd";
  const Rendered r = RenderRib(GroundView("Surface \"irradiance\"", above));
  ASSERT_EQ(r.error, "");
  for (int k = -4; k <= 4; k += 2)
    for (int y = 2; y <= 6; y += 2) {
      const double x = 2.0 * k / 9, yy = 2.0 * (y - 4) / 9;
      EXPECT_NEAR(r.image.At(4 + k, y)[0], 0.5 * DiskFormFactor(1, 0.8, std::hypot(x, yy)), 0.01)
          << "at x " << x << " y " << yy;
    }
}

// A rectangle light of width w = 1 along x (long along y) at height 1 over
// the ground, and a half-plane occluder at height 1/2 over x < 0: the
// visible fraction of the light at ground point x is clamp(1/2 + x, 0, 1),
// a penumbra of width w h / (H - h) = 1.
std::string PenumbraScene(int samples) {
  WriteShader("constlight", "light constlight() { illuminate(P) { Cl = 1; } }\n");
  WriteShader("sumlight", "surface sumlight() { color c = 0; illuminance(P) { c += Cl; } Ci = c; Oi = 1; }\n");
  const std::string above =
      "AttributeBegin\nAttribute \"light\" \"nsamples\" [" + std::to_string(samples) +
      "] \"string shadows\" [\"on\"]\nAreaLightSource \"constlight\" 1\n"
      "Polygon \"P\" [-0.5 -4 1  0.5 -4 1  0.5 4 1  -0.5 4 1]\nAttributeEnd\n"
      "AttributeBegin\nPolygon \"P\" [-4 -4 0.5  0 -4 0.5  0 4 0.5  -4 4 0.5]\nAttributeEnd";
  return GroundView("Surface \"sumlight\"", above);
}

// RMS over the image of the difference to the visible fraction.
double PenumbraError(const Image& img) {
  double sum = 0;
  for (int y = 0; y < 9; ++y)
    for (int k = -4; k <= 4; ++k) {
      const double x = 2.0 * k / 9, expected = std::clamp(0.5 + x, 0.0, 1.0);
      sum += std::pow(img.At(4 + k, y)[0] - expected, 2);
    }
  return std::sqrt(sum / 81);
}

TEST(AreaLight, ARectangleLightsPenumbraIsTheVisibleFractionAndConverges) {
  const Rendered many = RenderRib(PenumbraScene(256));
  ASSERT_EQ(many.error, "");
  for (int y = 0; y < 9; ++y)
    for (int k = -4; k <= 4; ++k) {
      const double x = 2.0 * k / 9;
      EXPECT_NEAR(many.image.At(4 + k, y)[0], std::clamp(0.5 + x, 0.0, 1.0), 0.02) << "at x " << x << " row " << y;
    }
  // Outside the penumbra: fully lit or fully shadowed, whatever the samples.
  const Rendered few = RenderRib(PenumbraScene(4));
  ASSERT_EQ(few.error, "");
  EXPECT_EQ(few.image.At(0, 4)[0], 0.0f);
  EXPECT_NEAR(few.image.At(8, 4)[0], 1.0f, 1e-5);
  const double e4 = PenumbraError(few.image), e256 = PenumbraError(many.image);
  std::printf("penumbra RMS error: %.4f at 4 samples, %.4f at 256\n", e4, e256);
  EXPECT_LT(e256, e4 / 4);
}

TEST(AreaLight, WithoutShadowsTheOccluderIsIgnored) {
  WriteShader("constlight", "light constlight() { illuminate(P) { Cl = 1; } }\n");
  WriteShader("sumlight", "surface sumlight() { color c = 0; illuminance(P) { c += Cl; } Ci = c; Oi = 1; }\n");
  const std::string above =
      "AttributeBegin\nAreaLightSource \"constlight\" 1\n"
      "Polygon \"P\" [-0.5 -4 1  0.5 -4 1  0.5 4 1  -0.5 4 1]\nAttributeEnd\n"
      "AttributeBegin\nPolygon \"P\" [-4 -4 0.5  0 -4 0.5  0 4 0.5  -4 4 0.5]\nAttributeEnd";
  const Rendered r = RenderRib(GroundView("Surface \"sumlight\"", above));
  ASSERT_EQ(r.error, "");
  // The default 16 samples of Cl = 1, each weighted 1/16.
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(r.image.At(k, 4)[0], 1.0f, 1e-5);
}

// A narrow light at height 1 over x = 0 and a half-plane occluder at height
// 1/2 whose edge moves from x = -1/2 to 1/2 over the shutter: ground point
// x sees the light while the edge is left of x/2, for the fraction
// clamp(x/2 + 1/2, 0, 1) of the shutter.
TEST(AreaLight, AMovingOccluderBlursTheShadowOverTheShutter) {
  WriteShader("constlight", "light constlight() { illuminate(P) { Cl = 1; } }\n");
  WriteShader("sumlight", "surface sumlight() { color c = 0; illuminance(P) { c += Cl; } Ci = c; Oi = 1; }\n");
  const std::string above =
      "AttributeBegin\nAttribute \"light\" \"nsamples\" [256] \"string shadows\" [\"on\"]\n"
      "AreaLightSource \"constlight\" 1\nPolygon \"P\" [-0.01 -4 1  0.01 -4 1  0.01 4 1  -0.01 4 1]\nAttributeEnd\n"
      "AttributeBegin\nMotionBegin [0 1]\nTranslate -0.5 0 0\nTranslate 0.5 0 0\nMotionEnd\n"
      "Polygon \"P\" [-4 -4 0.5  0 -4 0.5  0 4 0.5  -4 4 0.5]\nAttributeEnd";
  std::string rib = GroundView("Surface \"sumlight\"", above);
  rib.insert(0, "Shutter 0 1\n");
  const Rendered r = RenderRib(rib);
  ASSERT_EQ(r.error, "");
  for (int k = -4; k <= 4; ++k) {
    const double x = 2.0 * k / 9;
    EXPECT_NEAR(r.image.At(4 + k, 4)[0], std::clamp(0.5 + x / 2, 0.0, 1.0), 0.03) << "at x " << x;
  }
}

// The penumbra scene with its occluder at height 0.2, displaced up by 0.3
// (with "trace" "displacements" [1]: traced at 0.5, the same penumbra of
// width 1; without: traced at 0.2, a penumbra of width 0.25).
std::string DisplacedOccluderScene(bool traceDisplacements) {
  WriteShader("constlight", "light constlight() { illuminate(P) { Cl = 1; } }\n");
  WriteShader("sumlight", "surface sumlight() { color c = 0; illuminance(P) { c += Cl; } Ci = c; Oi = 1; }\n");
  WriteShader("lift", "displacement lift() { P += vector \"world\" (0, 0, 0.3); N = calculatenormal(P); }\n");
  const std::string above =
      "AttributeBegin\nAttribute \"light\" \"nsamples\" [256] \"string shadows\" [\"on\"]\n"
      "AreaLightSource \"constlight\" 1\nPolygon \"P\" [-0.5 -4 1  0.5 -4 1  0.5 4 1  -0.5 4 1]\nAttributeEnd\n"
      "AttributeBegin\nAttribute \"displacementbound\" \"sphere\" [0.3]\nAttribute \"trace\" \"displacements\" [" +
      std::string(traceDisplacements ? "1" : "0") +
      "]\nDisplacement \"lift\"\nPolygon \"P\" [-4 -4 0.2  0 -4 0.2  0 4 0.2  -4 4 0.2]\nAttributeEnd";
  return GroundView("Surface \"sumlight\"", above);
}

TEST(AreaLight, TracedDisplacementsMoveTheOccluder) {
  const Rendered displaced = RenderRib(DisplacedOccluderScene(true));
  const Rendered flat = RenderRib(DisplacedOccluderScene(false));
  ASSERT_EQ(displaced.error, "");
  ASSERT_EQ(flat.error, "");
  for (int k = -4; k <= 4; ++k) {
    const double x = 2.0 * k / 9;
    // Height h: the light's visible fraction is clamp(1/2 + x (1 - h) / h).
    EXPECT_NEAR(displaced.image.At(4 + k, 4)[0], std::clamp(0.5 + x, 0.0, 1.0), 0.02) << "at x " << x;
    EXPECT_NEAR(flat.image.At(4 + k, 4)[0], std::clamp(0.5 + 4 * x, 0.0, 1.0), 0.02) << "at x " << x;
  }
}

TEST(AreaLight, WithoutGeometryItGivesNoLight) {
  WriteShader("constlight", "light constlight() { illuminate(P) { Cl = 1; } }\n");
  WriteShader("sumlight", "surface sumlight() { color c = 0; illuminance(P) { c += Cl; } Ci = c; Oi = 1; }\n");
  const Rendered r = RenderRib(GroundView("Surface \"sumlight\"", "AttributeBegin\nAreaLightSource \"constlight\" 1\nAttributeEnd"));
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(ChannelSum(r.image, 0), 0.0);
}

TEST(AreaLight, SettingsComeFromTheLightAttributes) {
  Attributes a;
  EXPECT_EQ(AreaLightSettingsOf(a).samples, kDefaultAreaLightSamples);
  EXPECT_FALSE(AreaLightSettingsOf(a).shadows);
  a.userAttributes["light:nsamples"].f = {1e9f};
  a.userAttributes["light:shadows"].s = {"on"};
  EXPECT_EQ(AreaLightSettingsOf(a).samples, kMaxAreaLightSamples);
  EXPECT_TRUE(AreaLightSettingsOf(a).shadows);
  a.userAttributes["light:nsamples"].f = {std::nanf("")};
  EXPECT_EQ(AreaLightSettingsOf(a).samples, 1);
}

}  // namespace
}  // namespace shl::reyes
