#include "shadeops/sh/irradiance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "shadeops/sh/envmap.h"
#include "shadeops/sh/projection.h"

namespace shl {
namespace {

TEST(ShIrradiance, ClampedCosineConstants) {
  // Ahat_l of eq. 29: pi, 2pi/3, pi/4, 0, -pi/24, 0, pi/64.
  const double expected[] = {kPi, 2 * kPi / 3, kPi / 4, 0, -kPi / 24, 0, kPi / 64};
  for (int l = 0; l < 7; ++l) EXPECT_NEAR(ShIrradianceFactor(l), expected[l], 1e-15) << l;
  EXPECT_NEAR(ShClampedCosineCoefficient(0), std::sqrt(kPi) / 2, 1e-15);
  EXPECT_NEAR(ShClampedCosineCoefficient(1), std::sqrt(kPi / 3), 1e-15);
  EXPECT_NEAR(ShClampedCosineCoefficient(2), std::sqrt(5 * kPi) / 8, 1e-15);
  // The clamped cosine max(z, 0) projected by quadrature reproduces A_l.
  auto c = ShProjectFunctionHemisphere(24, [](const DVec3& d) { return d.z; }, 40);
  ASSERT_TRUE(c.has_value());
  for (int l = 0; l < 24; ++l) {
    EXPECT_NEAR((*c)[ShIndex(l, 0)], ShClampedCosineCoefficient(l), 1e-13) << l;
    for (int m = 1; m <= l; ++m) EXPECT_NEAR((*c)[ShIndex(l, m)], 0.0, 1e-13);
  }
  // Large l stays finite and A_l decays as l^-2 (Ramamoorthi's asymptote).
  const double a1000 = std::abs(ShClampedCosineCoefficient(1000)),
               a2000 = std::abs(ShClampedCosineCoefficient(2000));
  EXPECT_TRUE(std::isfinite(a2000) && a2000 > 0);
  EXPECT_NEAR(a1000 / a2000, 4.0, 0.01);
}

TEST(ShIrradiance, MatrixEqualsNineTermSum) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 20; ++trial) {
    double L[9], E[9];
    for (double& v : L) v = g(rng);
    ShConvolveIrradiance(3, L, E);
    const DMat4 m = ShIrradianceMatrix(L);
    const DVec3 n = glm::normalize(DVec3(g(rng), g(rng), g(rng)));
    const glm::dvec4 v(n, 1.0);
    EXPECT_NEAR(glm::dot(v, m * v), ShReconstruct(3, E, n), 1e-12);
    float Lf[9];
    for (int i = 0; i < 9; ++i) Lf[i] = float(L[i]);
    EXPECT_NEAR(ShIrradiance(ShIrradianceMatrix(Lf), Vec3(n)), ShReconstruct(3, E, n), 1e-5);
  }
}

// A sky with a soft sun, as a lat-long map.
Image TestSky(int width) {
  Image img(width, width / 2, 3);
  const DVec3 sun = glm::normalize(DVec3(1, 0.5, 0.7));
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const DVec3 d = LatLongDirection(x + 0.5, y + 0.5, img.width, img.height);
      const double v = 0.5 + 0.3 * std::max(0.0, d.z) + 3 * std::pow(std::max(0.0, glm::dot(d, sun)), 8);
      float* p = img.At(x, y);
      p[0] = float(v);
      p[1] = float(0.8 * v);
      p[2] = float(0.6 * v + 0.1);
    }
  return img;
}

// The 9-term irradiance against a brute-force integral over the map's texels.
// Bound: |E - E9| <= sum_{l>=3} |Ahat_l| |L_l| sqrt((2l+1)/4pi) (Cauchy-Schwarz
// on the omitted bands, computed from the map's own 24-band projection), and
// Ramamoorthi's average accuracy of at least 98% for non-negative lighting.
TEST(ShIrradiance, NineTermMatchesBruteForceWithinBound) {
  const Image sky = TestSky(128);
  auto sh = ProjectLatLong(sky, 24);
  ASSERT_TRUE(sh.has_value());
  double bound = 0;
  for (int l = 3; l < 24; ++l) {
    double norm2 = 0;
    for (int i = l * l; i < (l + 1) * (l + 1); ++i) norm2 += double(sh->coefficients[i].x) * sh->coefficients[i].x;
    bound += std::abs(ShIrradianceFactor(l)) * std::sqrt(norm2) * std::sqrt((2 * l + 1) / (4 * kPi));
  }
  float L[9];
  for (int i = 0; i < 9; ++i) L[i] = sh->coefficients[i].x;
  const Mat4 m = ShIrradianceMatrix(L);
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g;
  double sumErr = 0, sumE = 0, maxErr = 0;
  for (int k = 0; k < 64; ++k) {
    const DVec3 n = glm::normalize(DVec3(g(rng), g(rng), g(rng)));
    double brute = 0;
    for (int y = 0; y < sky.height; ++y) {
      const double dOmega = LatLongTexelSolidAngle(y, sky.width, sky.height);
      for (int x = 0; x < sky.width; ++x) {
        const DVec3 d = LatLongDirection(x + 0.5, y + 0.5, sky.width, sky.height);
        brute += sky.At(x, y)[0] * std::max(0.0, glm::dot(n, d)) * dOmega;
      }
    }
    const double e9 = ShIrradiance(m, Vec3(n));
    maxErr = std::max(maxErr, std::abs(e9 - brute));
    sumErr += std::abs(e9 - brute);
    sumE += brute;
    EXPECT_LE(std::abs(e9 - brute), bound + 1e-3 * brute) << k;
  }
  EXPECT_LT(sumErr / sumE, 0.02);
  EXPECT_GT(maxErr, 0.0);
}

}  // namespace
}  // namespace shl
