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

// Rotations that stress Euler-angle code: identity, quarter and half turns
// about each axis, middle angle at or within 1e-12..1e-5 of 0 and pi.
std::vector<DMat3> HardRotations() {
  std::vector<DMat3> rots{DMat3(1.0)};
  for (const DVec3 axis : {DVec3(1, 0, 0), DVec3(0, 1, 0), DVec3(0, 0, 1), DVec3(1, 1, 1)})
    for (double angle : {0.5 * kPi, kPi, -0.5 * kPi, 1e-13})
      rots.push_back(AxisAngle(axis, angle));
  for (double e : {0.0, 1e-12, 1e-9, 1e-8, 2e-8, 1e-7, 1e-5}) {
    rots.push_back(Zyz(0.4, e, -1.3));
    rots.push_back(Zyz(2.4, kPi - e, 0.3));
    rots.push_back(Zyz(-0.4, -e, 1.9));
  }
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 40; ++i) rots.push_back(AxisAngle({u(rng), u(rng), u(rng)}, 3.2 * u(rng)));
  return rots;
}

// Build takes band 2 from the closed form; the recurrence-only build
// is the reference. Higher bands grow from band 2, so they must agree too.
TEST(ShRotation, ClosedFormBandsEqualRecurrence) {
  for (const DMat3& r : HardRotations()) {
    const ShRotation closed(6, r), reference = ShRotation::ByRecurrence(6, r);
    for (int l = 0; l < 6; ++l)
      for (int k = 0; k < (2 * l + 1) * (2 * l + 1); ++k)
        ASSERT_NEAR(closed.Band(l)[k], reference.Band(l)[k], 1e-12) << "band " << l << " entry " << k;
  }
}

// Hand-derived cases for our signs (Y_1^-1 = -k y, Y_1^0 = k z, Y_1^1 = -k x,
// Y_2^-2 = k' 2xy, Y_2^2 = k' (x^2 - y^2)), with g(w) = f(R^T w):
// Rz(90 deg): R^T w = (y, -x, z), so -x becomes -y: Y_1^1 -> Y_1^-1.
// Rz(45 deg): x^2 - y^2 becomes 2xy: Y_2^2 -> Y_2^-2.
// Rx(90 deg): R^T w = (x, z, -y), so z becomes -y: Y_1^0 -> Y_1^-1.
TEST(ShRotation, ClosedFormsMatchHandDerivedCases) {
  double e3[9] = {0, 0, 0, 1, 0, 0, 0, 0, 0}, out[9];
  ShRotateDirect(2, AxisAngle({0, 0, 1}, 0.5 * kPi), e3, out);
  EXPECT_NEAR(out[1], 1.0, 1e-15);
  EXPECT_NEAR(out[2], 0.0, 1e-15);
  EXPECT_NEAR(out[3], 0.0, 1e-15);
  double e8[9] = {0, 0, 0, 0, 0, 0, 0, 0, 1};
  ShRotateDirect(3, AxisAngle({0, 0, 1}, 0.25 * kPi), e8, out);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(out[i], i == 4 ? 1.0 : 0.0, 1e-15) << i;
  double e2[9] = {0, 0, 1, 0, 0, 0, 0, 0, 0};
  ShRotateDirect(2, AxisAngle({1, 0, 0}, 0.5 * kPi), e2, out);
  EXPECT_NEAR(out[1], 1.0, 1e-15);
  EXPECT_NEAR(out[2], 0.0, 1e-15);
  // Band 3: Y_3^3 ~ cos(3 phi) turned by 30 degrees about z is
  // cos(3 phi - 90 deg) = sin(3 phi) ~ Y_3^-3 (both carry -a3).
  double e15[16] = {}, out16[16];
  e15[15] = 1;
  ShRotateDirect(4, AxisAngle({0, 0, 1}, kPi / 6), e15, out16);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(out16[i], i == 9 ? 1.0 : 0.0, 1e-15) << i;
  // Y_3^0 ~ 2z^3 - 3(x^2 + y^2) z is odd: a half turn about x flips it.
  double e12[16] = {};
  e12[12] = 1;
  ShRotateDirect(4, AxisAngle({1, 0, 0}, kPi), e12, out16);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(out16[i], i == 12 ? -1.0 : 0.0, 1e-15) << i;
  // A constant stays; band 0 is untouched.
  double c0[9] = {2.5, 0, 0, 0, 0, 0, 0, 0, 0};
  ShRotateDirect(3, AxisAngle({1, 2, 3}, 1.0), c0, out);
  EXPECT_EQ(out[0], 2.5);
  for (int i = 1; i < 9; ++i) EXPECT_NEAR(out[i], 0.0, 1e-15) << i;
}

// The matrix-free path at 4, 9 and 16 coefficients is purely the closed forms:
// equal to the recurrence's matrices to 1e-12 in double and 1e-6 in float,
// in place or not, for every hard rotation.
TEST(ShRotation, DirectClosedFormsEqualRecurrence) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  for (int bands : {2, 3, 4}) {
    const int n = ShCoefficientCount(bands);
    double maxErr = 0, maxErrF = 0;
    for (const DMat3& r : HardRotations()) {
      std::vector<double> c(n), a(n), b(n);
      for (auto& v : c) v = g(rng);
      ShRotation::ByRecurrence(bands, r).Apply(c.data(), a.data());
      ShRotateDirect(bands, r, c.data(), b.data());
      for (int i = 0; i < n; ++i) maxErr = std::max(maxErr, std::abs(a[i] - b[i]));
      b = c;
      ShRotateDirect(bands, r, b.data(), b.data());
      for (int i = 0; i < n; ++i) maxErr = std::max(maxErr, std::abs(a[i] - b[i]));
      std::vector<float> cf(c.begin(), c.end()), bf(n);
      ShRotateDirect(bands, r, cf.data(), bf.data());
      for (int i = 0; i < n; ++i) maxErrF = std::max(maxErrF, std::abs(bf[i] - a[i]));
    }
    EXPECT_LT(maxErr, 1e-12) << bands;
    EXPECT_LT(maxErrF, 1e-6) << bands;
  }
}

// Rotating by the closed forms then projecting equals projecting the
// rotated function, for 16 coefficients.
TEST(ShRotation, DirectRotateThenProjectEqualsProjectRotated) {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> g;
  for (const DMat3& r : {AxisAngle({0.2, -0.7, 0.4}, 2.1), Zyz(0.3, 1e-10, 1.2), DMat3(1.0)}) {
    std::vector<double> c(16), rotated(16);
    for (auto& v : c) v = g(rng);
    ShRotateDirect(4, r, c.data(), rotated.data());
    const DMat3 rt = glm::transpose(r);
    auto p = ShProjectFunction(4, [&](const DVec3& d) { return ShReconstruct(4, c.data(), rt * d); });
    ASSERT_TRUE(p.has_value());
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(rotated[i], (*p)[i], 1e-11) << i;
  }
}

// Many vectors with one rotation: the same as Apply on each, packed or
// strided (values between vectors untouched), in place, float and double,
// with a count that is not a multiple of the 8-vector block.
TEST(ShRotation, ApplyManyEqualsApplyPerVector) {
  std::mt19937_64 rng(41);
  std::normal_distribution<double> g;
  const int bands = 5, n = 25;
  const ShRotation rot(bands, AxisAngle({0.5, 0.1, -0.8}, 1.7));
  for (size_t stride : {size_t(0), size_t(n + 3)}) {
    const size_t count = 19, step = stride ? stride : n;
    std::vector<double> in(count * step), out(count * step, -7.0);
    for (auto& v : in) v = g(rng);
    rot.ApplyMany(count, in.data(), out.data(), stride);
    std::vector<float> inF(in.begin(), in.end()), inPlace = inF;
    rot.ApplyMany(count, inPlace.data(), inPlace.data(), stride);
    for (size_t k = 0; k < count; ++k) {
      std::vector<double> one(n);
      rot.Apply(&in[k * step], one.data());
      for (int i = 0; i < n; ++i) {
        ASSERT_NEAR(out[k * step + i], one[i], 1e-14) << k << " " << i;
        ASSERT_NEAR(inPlace[k * step + i], one[i], 1e-5) << k << " " << i;
      }
      for (size_t i = n; i < step; ++i) {
        EXPECT_EQ(out[k * step + i], -7.0);
        EXPECT_EQ(inPlace[k * step + i], inF[k * step + i]);
      }
    }
  }
}

// A reflection Q (det -1) through MakeOrthogonal gives the coefficients of
// f(Q^T w), checked against projecting that function directly.
TEST(ShRotation, MakeOrthogonalHandlesReflections) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g;
  const DMat3 mirrorZ(1, 0, 0, 0, 1, 0, 0, 0, -1);
  for (const DMat3& q : {mirrorZ, AxisAngle({1, -2, 0.5}, 0.9) * mirrorZ,
                         DMat3(-1.0) * AxisAngle({0.3, 0.3, 1}, 2.0)}) {
    const int bands = 6, n = 36;
    auto rot = ShRotation::MakeOrthogonal(bands, q);
    ASSERT_TRUE(rot.has_value()) << rot.message();
    std::vector<double> c(n), mapped(n);
    for (auto& v : c) v = g(rng);
    rot->Apply(c.data(), mapped.data());
    const DMat3 qt = glm::transpose(q);
    auto p = ShProjectFunction(bands, [&](const DVec3& d) { return ShReconstruct(bands, c.data(), qt * d); });
    ASSERT_TRUE(p.has_value());
    for (int i = 0; i < n; ++i) EXPECT_NEAR(mapped[i], (*p)[i], 1e-10) << i;
  }
  // Proper rotations give the same matrices as Make; junk is still refused.
  const DMat3 r = AxisAngle({1, 1, 0}, 0.4);
  auto a = ShRotation::MakeOrthogonal(4, r), b = ShRotation::Make(4, r);
  ASSERT_TRUE(a && b);
  for (int k = 0; k < 49; ++k) EXPECT_EQ(a->Band(3)[k], b->Band(3)[k]);
  EXPECT_FALSE(ShRotation::MakeOrthogonal(4, DMat3(2.0)).has_value());
  EXPECT_FALSE(ShRotation::MakeOrthogonal(40, mirrorZ).has_value());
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
  // The checked entry point rejects what Make rejects, for the closed-form
  // band counts too, and names the problem.
  const Status reflection = ShRotate(3, DMat3(1, 0, 0, 0, -1, 0, 0, 0, 1), in, out);
  ASSERT_FALSE(reflection.ok());
  EXPECT_NE(reflection.message().find("reflection"), std::string::npos);
  EXPECT_FALSE(ShRotate(3, DMat3(1.0) * 1.01, in, out).ok());
  EXPECT_FALSE(ShRotate(2, nan, in, out).ok());
  EXPECT_FALSE(ShRotate(0, DMat3(1.0), in, out).ok());
}

}  // namespace
}  // namespace shl
