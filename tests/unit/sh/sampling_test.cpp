#include "shadeops/sh/sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace shl {
namespace {

std::vector<Vec3> Make(SampleDistribution d, int rows, int cols, uint64_t seed,
                       SampleDomain domain = SampleDomain::Sphere) {
  SampleOptions o;
  o.distribution = d;
  o.seed = seed;
  o.domain = domain;
  auto s = GenerateSamples(rows, cols, o);
  EXPECT_TRUE(s.has_value());
  return s ? *s : std::vector<Vec3>{};
}

const SampleDistribution kAll[] = {SampleDistribution::Stratified, SampleDistribution::Hammersley,
                                   SampleDistribution::Halton};

TEST(ShSampling, RadicalInverse) {
  EXPECT_DOUBLE_EQ(RadicalInverse(0, 2), 0.0);
  EXPECT_DOUBLE_EQ(RadicalInverse(1, 2), 0.5);
  EXPECT_DOUBLE_EQ(RadicalInverse(6, 2), 0.375);   // 110b -> 0.011b
  EXPECT_DOUBLE_EQ(RadicalInverse(5, 3), 7.0 / 9);  // 12_3 -> 0.21_3
}

TEST(ShSampling, DeterministicPerSeedAndUnitLength) {
  for (SampleDistribution d : kAll) {
    const auto a = Make(d, 16, 16, 42), b = Make(d, 16, 16, 42), c = Make(d, 16, 16, 43);
    ASSERT_EQ(a.size(), 256u);
    EXPECT_EQ(a, b) << SampleDistributionName(d);
    EXPECT_NE(a, c) << SampleDistributionName(d);
    for (const Vec3& v : a) EXPECT_NEAR(glm::length(v), 1.f, 1e-6f);
  }
}

// Area preservation: moments of a uniform distribution on the sphere
// (E[z] = 0, E[z^2] = 1/3, E[x] = E[y] = 0) and the hemisphere (E[z] = 1/2).
TEST(ShSampling, UniformMoments) {
  for (SampleDistribution d : kAll) {
    for (SampleDomain dom : {SampleDomain::Sphere, SampleDomain::Hemisphere}) {
      const auto s = Make(d, 64, 64, 1, dom);
      double mx = 0, my = 0, mz = 0, mz2 = 0;
      for (const Vec3& v : s) {
        mx += v.x;
        my += v.y;
        mz += v.z;
        mz2 += double(v.z) * v.z;
        if (dom == SampleDomain::Hemisphere) {
          EXPECT_GE(v.z, 0.f);
        }
      }
      const double n = double(s.size());
      EXPECT_NEAR(mx / n, 0, 2e-3) << SampleDistributionName(d);
      EXPECT_NEAR(my / n, 0, 2e-3) << SampleDistributionName(d);
      EXPECT_NEAR(mz / n, dom == SampleDomain::Sphere ? 0.0 : 0.5, 2e-3) << SampleDistributionName(d);
      EXPECT_NEAR(mz2 / n, 1.0 / 3, 2e-3) << SampleDistributionName(d);
    }
  }
}

// Stratification: one stratified sample per (z, phi) cell; Hammersley has one
// sample per z interval of size 2/n in base-2 elementary intervals.
TEST(ShSampling, Stratified) {
  const int rows = 8, cols = 12;
  const auto s = Make(SampleDistribution::Stratified, rows, cols, 5);
  std::vector<int> count(rows * cols, 0);
  for (const Vec3& v : s) {
    const int i = std::min(rows - 1, int((v.z + 1) / 2 * rows));
    double phi = std::atan2(v.y, v.x);
    if (phi < 0) phi += 2 * kPi;
    const int j = std::min(cols - 1, int(phi / (2 * kPi) * cols));
    ++count[i * cols + j];
  }
  for (int c : count) EXPECT_EQ(c, 1);

  const auto h = Make(SampleDistribution::Hammersley, 32, 32, 0);
  std::vector<int> zc(1024, 0);
  for (const Vec3& v : h) ++zc[std::min(1023, int((v.z + 1) / 2 * 1024 + 1e-4))];
  for (int c : zc) EXPECT_EQ(c, 1);
}

TEST(ShSampling, HaltonIsHierarchical) {
  const auto small = Make(SampleDistribution::Halton, 10, 10, 0);
  const auto big = Make(SampleDistribution::Halton, 30, 30, 0);
  for (size_t k = 0; k < small.size(); ++k) EXPECT_EQ(small[k], big[k]);
}

TEST(ShSampling, BadInput) {
  SampleOptions o;
  EXPECT_FALSE(GenerateSamples(0, 4, o).has_value());
  o.distribution = SampleDistribution::Halton;
  o.haltonBase2 = 9;
  auto bad = GenerateSamples(4, 4, o);
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.message().find("distinct primes"), std::string::npos);
  EXPECT_FALSE(ParseSampleDistribution("sobol").has_value());
  EXPECT_EQ(*ParseSampleDistribution("jittered"), SampleDistribution::Stratified);
  EXPECT_DOUBLE_EQ(SampleWeight(SampleDomain::Sphere, 4), kPi);
}

}  // namespace
}  // namespace shl
