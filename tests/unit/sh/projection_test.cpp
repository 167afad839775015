#include "shadeops/sh/projection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "shadeops/sh/irradiance.h"
#include "shadeops/sh/sampling.h"

namespace shl {
namespace {

ShBasisTable HammersleyTable(int bands, int rows, int cols) {
  SampleOptions o;
  auto dirs = GenerateSamples(rows, cols, o);
  auto t = ShBasisTable::Make(bands, *dirs, SampleWeight(SampleDomain::Sphere, dirs->size()));
  EXPECT_TRUE(t.has_value());
  return std::move(t).value();
}

TEST(ShProjection, ConstantProjectsToTwoSqrtPi) {
  auto c = ShProjectFunction(8, [](const DVec3&) { return 1.0; });
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR((*c)[0], 2 * std::sqrt(kPi), 1e-13);
  for (size_t i = 1; i < c->size(); ++i) EXPECT_NEAR((*c)[i], 0.0, 1e-13) << i;

  // Eq. 2.13 with the 4pi/N weight on 64x64 Hammersley samples.
  const ShBasisTable t = HammersleyTable(4, 64, 64);
  std::vector<float> ones(t.size(), 1.f), out(16);
  ASSERT_TRUE(ShProject(t, ones, out).ok());
  EXPECT_NEAR(out[0], 2 * std::sqrt(kPi), 1e-5);
  for (int i = 1; i < 16; ++i) EXPECT_NEAR(out[i], 0.0, 2e-3) << i;
}

TEST(ShProjection, ReconstructAndDot) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  std::vector<double> a(36), b(36);
  for (auto& v : a) v = g(rng);
  for (auto& v : b) v = g(rng);
  // Projecting a reconstruction gives the coefficients back.
  auto back = ShProjectFunction(6, [&](const DVec3& d) { return ShReconstruct(6, a.data(), d); });
  ASSERT_TRUE(back.has_value());
  for (int i = 0; i < 36; ++i) EXPECT_NEAR((*back)[i], a[i], 1e-12);
  // Eq. 3.20: the integral of the product equals the dot product.
  auto prod = ShProjectFunction(1, [&](const DVec3& d) {
    return ShReconstruct(6, a.data(), d) * ShReconstruct(6, b.data(), d);
  });
  EXPECT_NEAR((*prod)[0] * 2 * std::sqrt(kPi), ShDot(std::span<const double>(a), b), 1e-11);
}

TEST(ShProjection, TransferVectors) {
  const ShBasisTable t = HammersleyTable(4, 128, 128);
  const Vec3 n = glm::normalize(Vec3(0.2f, -0.4f, 0.9f));
  std::vector<uint8_t> all(t.size(), 1), upper(t.size());
  for (size_t k = 0; k < t.size(); ++k) upper[k] = t.dirs[k].z > 0 ? 1 : 0;
  std::vector<float> vis(16), shadowed(16), unshadowed(16);
  double exact[16];
  ShUnshadowedDiffuseExact(4, DVec3(n), exact);
  ASSERT_TRUE(ShProjectShadowedDiffuse(t, all, n, shadowed).ok());
  ASSERT_TRUE(ShProjectUnshadowedDiffuse(t, n, unshadowed).ok());
  for (int i = 0; i < 16; ++i) {
    EXPECT_FLOAT_EQ(shadowed[i], unshadowed[i]);  // V = 1 everywhere: eq. 2.12 == eq. 2.11
    EXPECT_NEAR(unshadowed[i], exact[i], 3e-3) << i;
  }
  EXPECT_NEAR(exact[0], kPi * 0.5 / std::sqrt(kPi), 1e-12);  // A_0 Y_00
  // Upper-hemisphere visibility: a step in z, whose coefficients are the
  // projection of (z > 0): c_00 = sqrt(pi), c_10 = sqrt(3 pi)/2, c_20 = 0.
  ASSERT_TRUE(ShProjectVisibility(t, upper, vis).ok());
  EXPECT_NEAR(vis[0], std::sqrt(kPi), 2e-3);
  EXPECT_NEAR(vis[2], std::sqrt(3 * kPi) / 2, 2e-3);
  EXPECT_NEAR(vis[6], 0.0, 2e-3);
  // Size mismatches are errors.
  std::vector<uint8_t> shortVis(3, 1);
  EXPECT_FALSE(ShProjectVisibility(t, shortVis, vis).ok());
  std::vector<float> tooSmall(4);
  EXPECT_FALSE(ShProjectVisibility(t, all, tooSmall).ok());
}

TEST(ShProjection, SamplesCosineAndHemisphereVariants) {
  // Hemisphere callback projection of z on z > 0 = cosine-weighted constant.
  auto h = ShProjectFunctionHemisphere(3, [](const DVec3& d) { return d.z; });
  ASSERT_TRUE(h.has_value());
  for (int l = 0; l < 3; ++l)
    EXPECT_NEAR((*h)[ShIndex(l, 0)], ShClampedCosineCoefficient(l), 1e-12) << l;
  // Sampled, cosine-weighted about +z: same numbers to sampling accuracy.
  SampleOptions o;
  o.domain = SampleDomain::Hemisphere;
  auto dirs = GenerateSamples(64, 64, o);
  std::vector<float> ones(dirs->size(), 1.f), out(9);
  const Vec3 up(0, 0, 1);
  ASSERT_TRUE(ShProjectSamples(3, *dirs, ones, SampleWeight(SampleDomain::Hemisphere, dirs->size()),
                               out, &up)
                  .ok());
  for (int l = 0; l < 3; ++l)
    EXPECT_NEAR(out[ShIndex(l, 0)], ShClampedCosineCoefficient(l), 1e-3) << l;
  std::vector<Vec3> bad = {Vec3(0, 0, 2)};
  std::vector<float> one = {1.f};
  EXPECT_FALSE(ShProjectSamples(3, bad, one, 1.0, out).ok());
  EXPECT_FALSE(ShBasisTable::Make(3, bad, 1.0).has_value());
  EXPECT_FALSE(ShProjectFunction(0, [](const DVec3&) { return 1.0; }).has_value());
}

TEST(ShProjection, Windowing) {
  EXPECT_DOUBLE_EQ(ShWindowFactor(ShWindow::Hanning, 0, 4), 1.0);
  EXPECT_DOUBLE_EQ(ShWindowFactor(ShWindow::Hanning, 2, 4), 0.5);
  EXPECT_NEAR(ShWindowFactor(ShWindow::Lanczos, 2, 4), 2 / kPi, 1e-15);
  EXPECT_DOUBLE_EQ(ShWindowFactor(ShWindow::None, 3, 4), 1.0);
  std::vector<float> c(16, 1.f);
  ShApplyWindow(ShWindow::Hanning, 4, c.data());
  EXPECT_FLOAT_EQ(c[0], 1.f);
  EXPECT_FLOAT_EQ(c[ShIndex(2, -1)], 0.5f);
  EXPECT_NEAR(c[ShIndex(3, 3)], 0.5 * (1 + std::cos(3 * kPi / 4)), 1e-7);
  // Windowing a projection reduces ringing of a step: the reconstruction of
  // the windowed upper-hemisphere indicator overshoots less.
  auto raw = ShProjectFunction(8, [](const DVec3& d) { return d.z > 0 ? 1.0 : 0.0; }, 64);
  auto win = ShProjectFunction(8, [](const DVec3& d) { return d.z > 0 ? 1.0 : 0.0; }, 64,
                               ShWindow::Lanczos);
  double overRaw = 0, overWin = 0;
  for (int i = 0; i <= 200; ++i) {
    const double t = kPi * i / 200;
    const DVec3 d(std::sin(t), 0, std::cos(t));
    overRaw = std::max(overRaw, ShReconstruct(8, raw->data(), d) - 1);
    overWin = std::max(overWin, ShReconstruct(8, win->data(), d) - 1);
  }
  EXPECT_GT(overRaw, 0.05);
  EXPECT_LT(overWin, overRaw / 2);
  EXPECT_FALSE(ParseShWindow("kaiser").has_value());
}

}  // namespace
}  // namespace shl
