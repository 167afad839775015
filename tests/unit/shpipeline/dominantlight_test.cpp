// The hybrid of issue 14: the dominant light split off a lat-long map
// (pipeline/dominantlight.h), the sky's SH plus the traced sun against the
// whole map's SH, and the traced sun's shadows (TraceLights).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../scratch.h"
#include "pipeline/dominantlight.h"
#include "pipeline/relight.h"
#include "raytrace/mesh.h"
#include "raytrace/scene.h"
#include "shadeops/sh/basis.h"
#include "shadeops/sh/envmap.h"
#include "util/imageio.h"

namespace shl {
namespace {

// A 256 x 128 sky of radiance (0.2, 0.3, 0.5) with a 3 x 3 texel sun of
// (1000, 900, 800) centred on texel (sx, sy).
Image SkyWithSun(int sx, int sy) {
  Image map(256, 128, 3);
  for (int y = 0; y < map.height; ++y)
    for (int x = 0; x < map.width; ++x) {
      float* p = map.At(x, y);
      p[0] = 0.2f, p[1] = 0.3f, p[2] = 0.5f;
      if (std::abs(x - sx) <= 1 && std::abs(y - sy) <= 1) p[0] = 1000, p[1] = 900, p[2] = 800;
    }
  return map;
}

TEST(DominantLight, SplitsTheSunWithItsEnergyAndLeavesTheSky) {
  Image map = SkyWithSun(40, 30);
  double expected = 0;  // the red excess: (1000 - 0.2) over the 9 texels' solid angles
  for (int y = 29; y <= 31; ++y) expected += 3 * (1000 - 0.2) * LatLongTexelSolidAngle(y, 256, 128);
  auto sun = SplitDominantLight(map, LatLongLayout::Thesis, 3.0, "sky");
  ASSERT_TRUE(sun) << sun.message();
  EXPECT_NEAR(sun->intensity.x, expected, 1e-4 * expected);
  EXPECT_NEAR(sun->fill.x, 0.2f, 1e-6f);
  EXPECT_NEAR(sun->fill.z, 0.5f, 1e-6f);
  // The excess-weighted direction lies within a texel of the sun's centre.
  const DVec3 centre = LatLongDirection(40.5, 30.5, 256, 128);
  EXPECT_GT(glm::dot(sun->direction, centre), std::cos(glm::radians(0.5)));
  EXPECT_GE(sun->texels, 9);
  // The samples spread over the sun's texels (all equally bright: their
  // centres, in proportion), and average to its direction.
  ASSERT_EQ(int(sun->samples.size()), kSunSamples);
  DVec3 mean(0.0);
  for (const DVec3& d : sun->samples) {
    EXPECT_GT(glm::dot(d, centre), std::cos(glm::radians(2.5)));
    mean += d;
  }
  EXPECT_GT(glm::dot(glm::normalize(mean), sun->direction), std::cos(glm::radians(0.2)));
  EXPECT_LT(glm::dot(sun->samples.front(), sun->samples.back()), std::cos(glm::radians(1.0)));
  // What is left is the plain sky everywhere.
  for (int y = 0; y < map.height; ++y)
    for (int x = 0; x < map.width; ++x) ASSERT_NEAR(map.At(x, y)[0], 0.2f, 1e-6f) << x << "," << y;
}

TEST(DominantLight, SkyShPlusTheSunAsADeltaIsTheWholeMapsSh) {
  const int bands = 6;
  Image whole = SkyWithSun(170, 20), sky = whole;
  auto sun = SplitDominantLight(sky, LatLongLayout::Blender, 2.0, "sky");
  ASSERT_TRUE(sun) << sun.message();
  auto a = ProjectLatLong(whole, bands, ShWindow::None, "whole", LatLongLayout::Blender);
  auto b = ProjectLatLong(sky, bands, ShWindow::None, "sky", LatLongLayout::Blender);
  ASSERT_TRUE(a && b);
  std::vector<double> y(size_t(bands * bands));
  ShEvalGeneric(bands, sun->direction, y.data());
  for (int i = 0; i < bands * bands; ++i) {
    // The sun is 3 texels (2 degrees) wide: a delta up to a relative
    // error of about l^2 (angular radius)^2 / 4 in band l.
    const double sum = b->coefficients[i].x + sun->intensity.x * y[i];
    EXPECT_NEAR(sum, a->coefficients[i].x, 2e-3 * sun->intensity.x) << "coefficient " << i;
  }
}

// The share says whether a map has a dominant light: the sun's excess
// luminance over the whole map's (both times solid angle), in closed form
// for the test sky; none at all for a uniform sky, whose brightest cone is
// no brighter than its ring.
TEST(DominantLight, ShareIsTheSunsPartOfTheMapsLight) {
  const auto luminance = [](double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; };
  Image map = SkyWithSun(40, 30);
  double sun = 0;
  for (int y = 29; y <= 31; ++y) sun += 3 * LatLongTexelSolidAngle(y, 256, 128);
  const double sky = luminance(0.2, 0.3, 0.5), excess = (luminance(1000, 900, 800) - sky) * sun;
  const double total = sky * 4 * kPi + excess;  // the sky over the sphere plus the sun's excess
  auto split = SplitDominantLight(map, LatLongLayout::Thesis, 3.0, "sky");
  ASSERT_TRUE(split) << split.message();
  EXPECT_NEAR(split->share, excess / total, 1e-4 * excess / total);
  EXPECT_GT(split->share, kDominantLightShare);
  Image uniform(256, 128, 3, 0.4f);
  auto none = SplitDominantLight(uniform, LatLongLayout::Thesis, 3.0, "uniform");
  ASSERT_TRUE(none) << none.message();
  EXPECT_NEAR(none->share, 0, 1e-6);
}

// With sunMinShare above the map's share nothing is split: the basis is the
// whole map's, as without traceSun; at or below it the sun is traced.
TEST(DominantLight, RelightBasisSplitsOnlyADominantSun) {
  const std::string path = test::ProcessScratchDir("dominantlight") + "minshare.exr";
  ASSERT_TRUE(WriteImage(path, SkyWithSun(100, 40)).ok());
  LightSpec whole;
  whole.kind = LightSpec::Kind::Environment;
  whole.path = path;
  LightSpec strict = whole, lenient = whole;
  strict.traceSun = lenient.traceSun = true;
  const Mat3 identity(1.0f);
  auto a = MakeRelightBasis({whole}, 3, identity, MapUp::Z);
  auto probe = MakeRelightBasis({lenient}, 3, identity, MapUp::Z);
  ASSERT_TRUE(a && probe) << a.message() << probe.message();
  ASSERT_EQ(probe->sunShares.size(), 1u);
  const double share = probe->sunShares[0];
  strict.sunMinShare = share * 1.01;
  lenient.sunMinShare = share * 0.99;
  auto s = MakeRelightBasis({strict}, 3, identity, MapUp::Z), l = MakeRelightBasis({lenient}, 3, identity, MapUp::Z);
  ASSERT_TRUE(s && l) << s.message() << l.message();
  EXPECT_TRUE(s->traced.empty());
  ASSERT_EQ(s->sunShares.size(), 1u);
  EXPECT_EQ(s->sunShares[0], share);
  for (size_t i = 0; i < a->environment.size(); ++i) EXPECT_EQ(s->environment[i], a->environment[i]) << i;
  EXPECT_EQ(l->traced.size(), 1u);
  EXPECT_LT(l->environment[0].x, 0.99f * a->environment[0].x);  // the sun's light left the SH
}

TEST(DominantLight, RejectsBadMapsAndCones) {
  Image notLatLong(10, 10, 3, 1.f), dark(16, 8, 3, 0.f), ok = SkyWithSun(10, 4);
  EXPECT_FALSE(SplitDominantLight(notLatLong, LatLongLayout::Thesis, 3, "a.exr"));
  EXPECT_FALSE(SplitDominantLight(dark, LatLongLayout::Thesis, 3, "dark.exr"));
  EXPECT_FALSE(SplitDominantLight(ok, LatLongLayout::Thesis, 0, "ok.exr"));
  EXPECT_FALSE(SplitDominantLight(ok, LatLongLayout::Thesis, 60, "ok.exr"));
  const auto msg = SplitDominantLight(dark, LatLongLayout::Thesis, 3, "dark.exr").message();
  EXPECT_NE(msg.find("dark.exr"), std::string::npos) << msg;
}

// Through the relight basis, in a y-up world, the map turned by 90 degrees
// and the bake frame a camera: the sky's environment SH plus the traced sun
// as a delta in the bake frame equals the unsplit map's environment SH.
TEST(DominantLight, RelightBasisKeepsTheSunWhereTheMapPutsIt) {
  const std::string path = test::ProcessScratchDir("dominantlight") + "sun.exr";
  ASSERT_TRUE(WriteImage(path, SkyWithSun(100, 40)).ok());
  const int bands = 5;
  // A rotation (a camera frame) of the bake: about x by 30 degrees.
  const float c = std::cos(glm::radians(30.f)), s = std::sin(glm::radians(30.f));
  const Mat3 worldToFrame(Vec3(1, 0, 0), Vec3(0, c, s), Vec3(0, -s, c));
  LightSpec whole;
  whole.kind = LightSpec::Kind::Environment;
  whole.path = path;
  whole.rotationDegrees = 90;
  LightSpec split = whole;
  split.traceSun = true;
  auto a = MakeRelightBasis({whole}, bands, worldToFrame, MapUp::Y, LatLongLayout::Thesis);
  auto b = MakeRelightBasis({split}, bands, worldToFrame, MapUp::Y, LatLongLayout::Thesis);
  ASSERT_TRUE(a && b) << a.message() << b.message();
  ASSERT_EQ(b->traced.size(), 1u);
  EXPECT_TRUE(a->traced.empty());
  const RelightBasis::TracedLight& sun = b->traced[0];
  std::vector<double> y(size_t(bands * bands));
  ShEvalGeneric(bands, glm::normalize(DVec3(worldToFrame * sun.direction)), y.data());
  for (int i = 0; i < bands * bands; ++i)
    EXPECT_NEAR(b->environment[i].y + sun.intensity.y * y[i], a->environment[i].y, 2e-3 * sun.intensity.y)
        << "coefficient " << i;
}

TEST(DominantLight, TracedSunCastsTheShadowOfAnOccluder) {
  // Points on the plane z = 0 facing +z, the sun straight above at 45
  // degrees towards +x, and a 1 x 1 square at height 1 over [0,1]^2: its
  // shadow is the square shifted by -1 in x.
  TriangleMesh roof;
  roof.positions = {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  roof.indices = {0, 1, 2, 0, 2, 3};
  Scene scene;
  ASSERT_TRUE(scene.AddMesh(roof, "roof"));
  ASSERT_TRUE(scene.Commit().ok());
  RelightBasis basis;
  basis.bands = 1;
  basis.hasEnvironment = true;
  const Vec3 l = glm::normalize(Vec3(1, 0, 1));
  basis.traced.push_back({l, Vec3(2, 3, 4)});
  std::vector<Vec3> p = {{-0.5f, 0.5f, 0}, {0.5f, 0.5f, 0}, {1.5f, 0.5f, 0}, {-0.5f, 1.5f, 0}};
  std::vector<Vec3> n(p.size(), Vec3(0, 0, 1));
  std::vector<float> r(p.size(), 0.01f);
  std::vector<Vec3> irradiance(p.size(), Vec3(1.0f));
  ASSERT_TRUE(TraceLights(basis, scene, p, n, r, true, irradiance.data()).ok());
  const float cosine = l.z;
  EXPECT_EQ(irradiance[0], Vec3(1.0f));                                // under the shadow
  EXPECT_NEAR(irradiance[1].y, 1 + 3 * cosine, 1e-6f);                 // the sun passes beside the roof
  EXPECT_NEAR(irradiance[2].z, 1 + 4 * cosine, 1e-6f);
  EXPECT_NEAR(irradiance[3].x, 1 + 2 * cosine, 1e-6f);
  // Visibility transfer: no cosine.
  std::vector<Vec3> visible(p.size(), Vec3(0.0f));
  ASSERT_TRUE(TraceLights(basis, scene, p, n, r, false, visible.data()).ok());
  EXPECT_NEAR(visible[2].x, 2, 1e-6f);
  EXPECT_EQ(visible[0], Vec3(0.0f));
  // A light of two samples shares its intensity: from (-0.5, 0.5, 0) the
  // ray along +x,+z is blocked, the one straight up (beside the roof) not.
  RelightBasis soft = basis;
  soft.traced[0].samples = {l, Vec3(0, 0, 1)};
  std::vector<Vec3> half(1, Vec3(0.0f));
  ASSERT_TRUE(TraceLights(soft, scene, std::span(p).first(1), std::span(n).first(1), std::span(r).first(1), true,
                          half.data()).ok());
  EXPECT_NEAR(half[0].y, 3 * 0.5f * 1.0f, 1e-6f);
}

}  // namespace
}  // namespace shl
