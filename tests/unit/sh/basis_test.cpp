#include "shadeops/sh/basis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "shadeops/sh/projection.h"
#include "tests/unit/sh/thesis_sh.h"

namespace shl {
namespace {

DVec3 RandomDirection(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  return DirectionFromSpherical(std::acos(2 * u(rng) - 1), 2 * kPi * u(rng));
}

TEST(ShBasis, IndexAndCount) {
  EXPECT_EQ(ShIndex(0, 0), 0);
  EXPECT_EQ(ShIndex(1, -1), 1);
  EXPECT_EQ(ShIndex(1, 1), 3);
  EXPECT_EQ(ShIndex(3, 3), 15);
  EXPECT_EQ(ShCoefficientCount(4), 16);
  for (int i = 0; i < 1024; ++i) {
    const int l = ShBandOf(i);
    EXPECT_TRUE(l * l <= i && i < (l + 1) * (l + 1)) << i;
  }
}

// The convention: Y_1^-1 = -c y, Y_1^0 = c z, Y_1^1 = -c x, c = sqrt(3/4pi).
TEST(ShBasis, ThesisSignsOfBandsOneAndTwo) {
  const double c1 = std::sqrt(3 / (4 * kPi)), c2 = std::sqrt(15 / (4 * kPi));
  const DVec3 d = glm::normalize(DVec3(0.3, -0.5, 0.8));
  double y[16];
  ShEvalGeneric(3, d, y);
  EXPECT_NEAR(y[0], 0.5 / std::sqrt(kPi), 1e-15);
  EXPECT_NEAR(y[1], -c1 * d.y, 1e-15);
  EXPECT_NEAR(y[2], c1 * d.z, 1e-15);
  EXPECT_NEAR(y[3], -c1 * d.x, 1e-15);
  EXPECT_NEAR(y[4], c2 * d.x * d.y, 1e-14);
  EXPECT_NEAR(y[5], -c2 * d.y * d.z, 1e-14);
  EXPECT_NEAR(y[6], std::sqrt(5 / (16 * kPi)) * (3 * d.z * d.z - 1), 1e-14);
  EXPECT_NEAR(y[7], -c2 * d.x * d.z, 1e-14);
  EXPECT_NEAR(y[8], std::sqrt(15 / (16 * kPi)) * (d.x * d.x - d.y * d.y), 1e-14);
}

// Every basis function equals listing 4.1 at 10,000 random directions.
TEST(ShBasis, MatchesThesisListingInDouble) {
  std::mt19937_64 rng(7);
  constexpr int kBands = 16;
  std::vector<double> gen(kBands * kBands), fast(64);
  double maxGeneric = 0, maxFast = 0, maxSpherical = 0;
  for (int k = 0; k < 10000; ++k) {
    const DVec3 d = RandomDirection(rng);
    double theta, phi;
    SphericalFromDirection(d, theta, phi);
    ShEvalGeneric(kBands, d, gen.data());
    ShEvalFast(8, d, fast.data());
    for (int l = 0; l < kBands; ++l)
      for (int m = -l; m <= l; ++m) {
        const double ref = thesis::SphericalHarmonic(l, m, theta, phi);
        maxGeneric = std::max(maxGeneric, std::abs(gen[ShIndex(l, m)] - ref));
        if (l < 8) maxFast = std::max(maxFast, std::abs(fast[ShIndex(l, m)] - ref));
        if (k < 500)
          maxSpherical = std::max(maxSpherical, std::abs(ShBasis(l, m, theta, phi) - ref));
      }
  }
  EXPECT_LT(maxGeneric, 1e-12);
  EXPECT_LT(maxFast, 1e-12);
  EXPECT_LT(maxSpherical, 1e-12);
}

TEST(ShBasis, GenericFloatFastAndBatchAgree) {
  std::mt19937_64 rng(11);
  constexpr int kN = 1037;  // not a multiple of 16: exercises the tail
  std::vector<float> x(kN), y(kN), z(kN);
  std::vector<DVec3> dirs(kN);
  for (int k = 0; k < kN; ++k) {
    dirs[k] = RandomDirection(rng);
    x[k] = float(dirs[k].x);
    y[k] = float(dirs[k].y);
    z[k] = float(dirs[k].z);
  }
  for (int bands = 1; bands <= kShMaxFastBands; ++bands) {
    const int n = ShCoefficientCount(bands);
    std::vector<float> batch(size_t(n) * kN), g(n), f(n);
    std::vector<double> ref(n);
    ShEvalFastBatch(bands, kN, x.data(), y.data(), z.data(), batch.data());
    double maxErr = 0, maxBatch = 0;
    for (int k = 0; k < kN; ++k) {
      const Vec3 d(x[k], y[k], z[k]);
      ShEvalGeneric(bands, d, g.data());
      ShEvalFast(bands, d, f.data());
      ShEvalGeneric(bands, DVec3(d), ref.data());
      for (int i = 0; i < n; ++i) {
        maxErr = std::max({maxErr, std::abs(g[i] - ref[i]), std::abs(f[i] - ref[i])});
        maxBatch = std::max(maxBatch, std::abs(batch[size_t(i) * kN + k] - ref[i]));
      }
    }
    // Scalar float paths round once from double; the batched kernel runs in
    // float (3e-7 is the accuracy goal for 16 coefficients).
    EXPECT_LT(maxErr, 1.2e-7) << bands << " bands";
    EXPECT_LT(maxBatch, bands <= 4 ? 3e-7 : 1e-6) << bands << " bands";
  }
  // The common 16-wide call writes straight into the caller's buffer.
  std::vector<float> b16(16 * 16);
  ShEvalFastBatch(4, 16, x.data(), y.data(), z.data(), b16.data());
  float one[16];
  ShEvalFast(4, Vec3(x[5], y[5], z[5]), one);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(b16[i * 16 + 5], one[i], 1e-6);
}

TEST(ShBasis, GenericFloatStableAtHighBands) {
  std::mt19937_64 rng(3);
  std::vector<float> f(kShMaxBands * kShMaxBands);
  std::vector<double> d(kShMaxBands * kShMaxBands);
  double maxErr = 0;
  for (int k = 0; k < 200; ++k) {
    const DVec3 dir = RandomDirection(rng);
    ShEvalGeneric(kShMaxBands, Vec3(dir), f.data());
    ShEvalGeneric(kShMaxBands, DVec3(Vec3(dir)), d.data());
    for (size_t i = 0; i < f.size(); ++i) {
      ASSERT_TRUE(std::isfinite(f[i]));
      maxErr = std::max(maxErr, std::abs(f[i] - d[i]));
    }
  }
  EXPECT_LT(maxErr, 2e-5);
}

// Gram matrix by a product rule that is exact for these polynomials.
TEST(ShBasis, OrthonormalByQuadrature) {
  constexpr int kBands = 16, kN = kBands * kBands;
  std::vector<double> zs, ws, y(kN), gram(size_t(kN) * kN, 0.0);
  const int order = kBands + 1, nPhi = 2 * kBands + 2;
  GaussLegendre(order, zs, ws);
  for (int i = 0; i < order; ++i)
    for (int j = 0; j < nPhi; ++j) {
      const double r = std::sqrt(1 - zs[i] * zs[i]), phi = 2 * kPi * j / nPhi;
      ShEvalGeneric(kBands, DVec3(r * std::cos(phi), r * std::sin(phi), zs[i]), y.data());
      const double w = ws[i] * 2 * kPi / nPhi;
      for (int a = 0; a < kN; ++a)
        for (int b = 0; b <= a; ++b) gram[size_t(a) * kN + b] += w * y[a] * y[b];
    }
  double maxErr = 0;
  for (int a = 0; a < kN; ++a)
    for (int b = 0; b <= a; ++b)
      maxErr = std::max(maxErr, std::abs(gram[size_t(a) * kN + b] - (a == b ? 1.0 : 0.0)));
  EXPECT_LT(maxErr, 1e-12);
}

TEST(ShBasis, CheckedApiRejectsBadInput) {
  std::vector<double> out(64);
  EXPECT_FALSE(ShEvalChecked(0, DVec3(0, 0, 1), out).ok());
  EXPECT_FALSE(ShEvalChecked(kShMaxBands + 1, DVec3(0, 0, 1), out).ok());
  const Status nan = ShEvalChecked(3, DVec3(std::nan(""), 0, 1), out);
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.message().find("not finite"), std::string::npos) << nan.message();
  const Status longDir = ShEvalChecked(3, DVec3(0, 0, 2), out);
  ASSERT_FALSE(longDir.ok());
  EXPECT_NE(longDir.message().find("not unit length"), std::string::npos) << longDir.message();
  const Status small = ShEvalChecked(9, DVec3(0, 0, 1), out);  // 81 > 64
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.message().find("81"), std::string::npos) << small.message();
  ASSERT_TRUE(ShEvalChecked(8, DVec3(0, 0, 1), out).ok());
  EXPECT_NEAR(out[ShIndex(1, 0)], std::sqrt(3 / (4 * kPi)), 1e-15);
  std::vector<float> outF(16);
  EXPECT_TRUE(ShEvalChecked(4, Vec3(1, 0, 0), outF).ok());
  EXPECT_NEAR(outF[ShIndex(1, 1)], -std::sqrt(3 / (4 * kPi)), 1e-7);
  EXPECT_NE(std::string(ShEvalFastBatchIsa()), "");
}

}  // namespace
}  // namespace shl
