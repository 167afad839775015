#include "shadeops/sh/rotation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "shadeops/sh/projection.h"

namespace shl {
namespace {

DMat3 AxisAngle(DVec3 axis, double angle) {
  return DMat3(glm::rotate(DMat4(1.0), angle, glm::normalize(axis)));
}

DMat3 Zyz(double a, double b, double c) {
  return AxisAngle({0, 0, 1}, a) * AxisAngle({0, 1, 0}, b) * AxisAngle({0, 0, 1}, c);
}

// Max |D c - project(f(R^T w))| for random band-limited f.
double RotateVsProject(int bands, const DMat3& r, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  const int n = ShCoefficientCount(bands);
  std::vector<double> c(n), rotated(n);
  for (auto& v : c) v = g(rng);
  ShRotation(bands, r).Apply(c.data(), rotated.data());
  const DMat3 rt = glm::transpose(r);
  auto p = ShProjectFunction(bands, [&](const DVec3& d) { return ShReconstruct(bands, c.data(), rt * d); });
  double err = 0;
  for (int i = 0; i < n; ++i) err = std::max(err, std::abs(rotated[i] - (*p)[i]));
  return err;
}

TEST(ShRotation, RotateThenProjectEqualsProjectThenRotate) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 6; ++trial) {
    const DMat3 r = AxisAngle({u(rng), u(rng), u(rng)}, 3 * u(rng));
    EXPECT_LT(RotateVsProject(8, r, trial), 1e-9) << trial;
  }
  EXPECT_LT(RotateVsProject(12, AxisAngle({1, 2, 3}, 0.7), 1), 1e-9);
  EXPECT_LT(RotateVsProject(2, AxisAngle({0, 1, 0}, 1.1), 2), 1e-12);
}

// Euler-angle methods lose precision where the middle angle is near 0 or pi;
// the matrix recurrence has no such singularity.
TEST(ShRotation, ExactNearThePoles) {
  const double tiny[] = {0.0, 1e-9, 1e-6, 1e-4};
  for (double e : tiny) {
    EXPECT_LT(RotateVsProject(8, Zyz(0.3, e, 1.2), 3), 1e-9) << e;
    EXPECT_LT(RotateVsProject(8, Zyz(0.3, kPi - e, 1.2), 4), 1e-9) << e;
    EXPECT_LT(RotateVsProject(8, AxisAngle({1, 0, 0}, kPi - e), 5), 1e-9) << e;
  }
}

TEST(ShRotation, ZFastPathMatchesMatrixAndMatricesAreOrthogonal) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g;
  std::vector<double> c(64), a(64), b(64);
  for (auto& v : c) v = g(rng);
  const double angle = 0.83;
  ShRotateZ(8, angle, c.data(), a.data());
  ShRotation(8, AxisAngle({0, 0, 1}, angle)).Apply(c.data(), b.data());
  for (int i = 0; i < 64; ++i) EXPECT_NEAR(a[i], b[i], 1e-13) << i;

  const ShRotation rot(8, AxisAngle({0.3, -1, 0.2}, 2.2));
  for (int l = 0; l < 8; ++l) {
    const int s = 2 * l + 1;
    const double* m = rot.Band(l);
    for (int i = 0; i < s; ++i)
      for (int j = 0; j < s; ++j) {
        double dot = 0;
        for (int k = 0; k < s; ++k) dot += m[i * s + k] * m[j * s + k];
        EXPECT_NEAR(dot, i == j ? 1.0 : 0.0, 1e-12);
      }
  }
  // In-place float application with 3 interleaved channels.
  std::vector<float> rgb(64 * 3), rgbOut(64 * 3);
  for (auto& v : rgb) v = float(g(rng));
  rgbOut = rgb;
  rot.Apply(rgbOut.data(), rgbOut.data(), 3);
  std::vector<float> green(64), greenRot(64);
  for (int i = 0; i < 64; ++i) green[i] = rgb[i * 3 + 1];
  rot.Apply(green.data(), greenRot.data());
  for (int i = 0; i < 64; ++i) EXPECT_NEAR(rgbOut[i * 3 + 1], greenRot[i], 1e-5);
}

// The matrix-free path agrees with the recurrence everywhere, including
// rotations whose Euler middle angle is 0, pi or within 1e-12 of them.
TEST(ShRotation, DirectMatchesMatricesIncludingPoles) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> g;
  std::vector<DMat3> rots;
  for (int i = 0; i < 10; ++i) rots.push_back(AxisAngle({u(rng), u(rng), u(rng)}, 3 * u(rng)));
  for (double e : {0.0, 1e-12, 1e-9, 1e-8, 2e-8, 1e-7, 1e-5}) {
    rots.push_back(Zyz(0.4, e, -1.3));
    rots.push_back(Zyz(2.4, kPi - e, 0.3));
    rots.push_back(Zyz(-0.4, -e, 1.9));
  }
  rots.push_back(DMat3(1.0));
  for (int bands : {3, 4, 8, 16}) {
    const int n = ShCoefficientCount(bands);
    double maxErr = 0;
    for (const DMat3& r : rots) {
      std::vector<double> c(n), a(n), b(n);
      for (auto& v : c) v = g(rng);
      ShRotation(bands, r).Apply(c.data(), a.data());
      ShRotateDirect(bands, r, c.data(), b.data());
      for (int i = 0; i < n; ++i) maxErr = std::max(maxErr, std::abs(a[i] - b[i]));
      std::vector<float> cf(c.begin(), c.end()), bf(n);
      ShRotateDirect(bands, r, cf.data(), cf.data());  // in place, float
      for (int i = 0; i < n; ++i) maxErr = std::max(maxErr, std::abs(cf[i] - a[i]) * 0.1);
    }
    EXPECT_LT(maxErr, 1e-6) << bands << " bands";
  }
}

TEST(ShRotation, CheckedRejectsNonRotations) {
  EXPECT_FALSE(ShRotation::Make(4, DMat3(2.0)).has_value());
  EXPECT_FALSE(ShRotation::Make(4, DMat3(1, 0, 0, 0, 1, 0, 0, 0, -1)).has_value());
  EXPECT_FALSE(ShRotation::Make(0, DMat3(1.0)).has_value());
  DMat3 nan(1.0);
  nan[1][1] = std::nan("");
  EXPECT_FALSE(ShRotation::Make(4, nan).has_value());
  std::vector<float> in(16, 1.f), out(16);
  EXPECT_TRUE(ShRotate(4, DMat3(1.0), in, out).ok());
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(out[i], 1.f, 1e-6f) << i;
  std::vector<float> small(8);
  EXPECT_FALSE(ShRotate(4, DMat3(1.0), in, small).ok());
}

}  // namespace
}  // namespace shl
