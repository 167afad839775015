#include "ptc/ptclookup.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>

namespace shl {
namespace {

PtcCloud RandomCloud(int n, unsigned seed) {
  PtcCloud c;
  EXPECT_TRUE(c.header.AddVariable(PtcType::Float, "occ").ok());
  EXPECT_TRUE(c.header.AddVariable(PtcType::Color, "Ci").ok());
  c.channels.resize(2);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1), s(-1, 1);
  for (int i = 0; i < n; ++i) {
    c.positions.emplace_back(u(rng), u(rng), u(rng));
    Vec3 nn(s(rng), s(rng), s(rng));
    c.normals.push_back(i % 17 == 0 ? Vec3(0) : glm::normalize(nn));
    c.radii.push_back(0.005f + 0.03f * u(rng));
    c.channels[0].push_back(u(rng));
    for (int k = 0; k < 3; ++k) c.channels[1].push_back(s(rng));
  }
  return c;
}

// The same filter over every point, in double.
void BruteForce(const PtcCloud& c, const Vec3& P, const Vec3& N, float filter, float out[4], int& contributors) {
  double sum[4] = {0, 0, 0, 0}, w = 0;
  contributors = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    const float wi = PtcLookupWeight(P, N, filter, c.positions[i], c.normals[i], c.radii[i]);
    if (wi <= 0) continue;
    ++contributors;
    w += wi;
    sum[0] += double(wi) * c.channels[0][i];
    for (int k = 0; k < 3; ++k) sum[1 + k] += double(wi) * c.channels[1][3 * i + k];
  }
  for (int k = 0; k < 4; ++k) out[k] = w > 0 ? float(sum[k] / w) : 0.f;
}

TEST(PtcLookup, Weight) {
  const Vec3 P(0), N(0, 0, 1);
  EXPECT_FLOAT_EQ(PtcLookupWeight(P, N, 0.1f, Vec3(0), N, 0.1f), 0.01f);  // at the centre: area only
  EXPECT_EQ(PtcLookupWeight(P, N, 0.1f, Vec3(0.2f, 0, 0), N, 0.1f), 0.f);  // at the reach: nothing
  const float half = PtcLookupWeight(P, N, 0.1f, Vec3(0.1f, 0, 0), N, 0.1f);
  EXPECT_NEAR(half, 0.01f * 0.75f * 0.75f, 1e-7);
  EXPECT_EQ(PtcLookupWeight(P, N, 0.1f, Vec3(0), -N, 0.1f), 0.f);  // facing away
  EXPECT_NEAR(PtcLookupWeight(P, N, 0.1f, Vec3(0), glm::normalize(Vec3(1, 0, 1)), 0.1f), 0.01f * std::sqrt(0.5f),
              1e-7);
  EXPECT_FLOAT_EQ(PtcLookupWeight(P, Vec3(0), 0.1f, Vec3(0), -N, 0.1f), 0.01f);  // no normal: no test
}

TEST(PtcLookup, MatchesBruteForce) {
  const PtcCloud c = RandomCloud(5000, 3);
  const PtcLookup lookup(c);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-0.1f, 1.1f), s(-1, 1);
  const int channels[] = {0, 1};
  int fallbacks = 0;
  for (int q = 0; q < 500; ++q) {
    const Vec3 P(u(rng), u(rng), u(rng));
    const Vec3 N = q % 5 == 0 ? Vec3(0) : glm::normalize(Vec3(s(rng), s(rng), s(rng)));
    const float filter = q % 3 == 0 ? 0.f : 0.05f * (q % 7);
    float got[4], want[4];
    int contributors;
    const PtcLookupResult r = lookup.Lookup(P, N, filter, channels, got);
    BruteForce(c, P, N, filter, want, contributors);
    ASSERT_EQ(r.contributors, contributors) << q;
    if (contributors == 0) {
      ++fallbacks;
      EXPECT_TRUE(r.fallback);
      // The nearest point, by brute force.
      size_t best = 0;
      for (size_t i = 1; i < c.size(); ++i)
        if (glm::dot(c.positions[i] - P, c.positions[i] - P) < glm::dot(c.positions[best] - P, c.positions[best] - P))
          best = i;
      EXPECT_EQ(got[0], c.channels[0][best]);
      EXPECT_EQ(got[3], c.channels[1][3 * best + 2]);
    } else {
      EXPECT_FALSE(r.fallback);
      for (int k = 0; k < 4; ++k) EXPECT_NEAR(got[k], want[k], 1e-5) << q << " " << k;
    }
  }
  EXPECT_GT(fallbacks, 0);  // both paths exercised
  EXPECT_LT(fallbacks, 400);

  // One channel alone gives the same as that part of both.
  const int only[] = {1};
  float a[3], b[4];
  lookup.Lookup(Vec3(0.5f), Vec3(0, 0, 1), 0.1f, only, a);
  lookup.Lookup(Vec3(0.5f), Vec3(0, 0, 1), 0.1f, channels, b);
  EXPECT_EQ(a[2], b[3]);
}

TEST(PtcLookup, SharedByThreads) {
  const PtcCloud c = RandomCloud(3000, 5);
  const PtcLookup lookup(c);
  const int channels[] = {0};
  std::vector<float> serial(200), parallel(200);
  auto query = [&](int q) {
    const float t = q / 200.f;
    float v;
    lookup.Lookup(Vec3(t, 1 - t, 0.5f), Vec3(0, 1, 0), 0.08f, channels, &v);
    return v;
  };
  for (int q = 0; q < 200; ++q) serial[q] = query(q);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int q = t; q < 200; q += 4) parallel[q] = query(q);
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(serial, parallel);
}

TEST(PtcLookup, EmptyCloudAndPointsWithin) {
  PtcCloud empty;
  ASSERT_TRUE(empty.header.AddVariable(PtcType::Float, "x").ok());
  empty.channels.resize(1);
  const PtcLookup none(empty);
  const int ch[] = {0};
  float v = 7;
  const PtcLookupResult r = none.Lookup(Vec3(0), Vec3(0), 1, ch, &v);
  EXPECT_EQ(v, 0.f);
  EXPECT_EQ(r.contributors, 0);

  const PtcCloud c = RandomCloud(2000, 9);
  const PtcLookup lookup(c);
  std::vector<uint32_t> got;
  lookup.PointsWithin(Vec3(0.5f), 0.2f, got);
  size_t want = 0;
  for (const Vec3& p : c.positions) want += glm::dot(p - Vec3(0.5f), p - Vec3(0.5f)) < 0.04f;
  EXPECT_EQ(got.size(), want);
  EXPECT_GT(want, 0u);
}

// --- relight: small searches go through each radius class's grid of cells,
// larger ones through its k-d tree: both find exactly the points within r,
// with radii over three decades, points far out (cell coordinates clamp)
// and a non-finite point (never within reach).
TEST(PtcLookup, GridAndTreeFindWhatBruteForceFinds) {
  PtcCloud c;
  ASSERT_TRUE(c.header.AddVariable(PtcType::Float, "v").ok());
  c.channels.resize(1);
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> u(0, 1), e(-4, -0.3f);
  for (int i = 0; i < 4000; ++i) {
    c.positions.emplace_back(u(rng), 0.2f * u(rng), u(rng));
    c.normals.emplace_back(0, 1, 0);
    c.radii.push_back(std::pow(10.f, e(rng)));
    c.channels[0].push_back(float(i));
  }
  for (float far : {3e7f, -3e7f}) {
    c.positions.emplace_back(far, 0, far), c.positions.emplace_back(far, 0.001f, far);
    for (int k = 0; k < 2; ++k) c.normals.emplace_back(0, 1, 0), c.radii.push_back(0.01f), c.channels[0].push_back(-1);
  }
  c.positions.emplace_back(std::nanf(""), 0, 0), c.normals.emplace_back(0), c.radii.push_back(0.01f);
  c.channels[0].push_back(-2);
  const PtcLookup lookup(c);
  std::vector<uint32_t> got;
  int found = 0;
  for (int q = 0; q < 400; ++q) {
    Vec3 P(u(rng), 0.2f * u(rng), u(rng));
    if (q == 0) P = Vec3(3e7f, 0, 3e7f);
    if (q == 1) P = Vec3(-3e7f, 0.0005f, -3e7f);
    const float r = std::pow(10.f, e(rng)) * (q % 3 == 0 ? 0.5f : q % 3 == 1 ? 1.f : 3.f);
    lookup.PointsWithin(P, r, got);
    std::sort(got.begin(), got.end());
    std::vector<uint32_t> want;
    for (size_t i = 0; i < c.size(); ++i)
      if (glm::dot(c.positions[i] - P, c.positions[i] - P) < r * r) want.push_back(uint32_t(i));
    ASSERT_EQ(got, want) << q << " r " << r;
    found += int(want.size());
  }
  EXPECT_GT(found, 400);  // the searches do find points

  // Lookups that reach no disk take the nearest point (the smallest index
  // among equally near ones), near the cloud or far from it.
  const int ch[] = {0};
  int fallbacks = 0;
  for (int q = 0; q < 300; ++q) {
    Vec3 P(u(rng), 0.2f + u(rng), u(rng));
    if (q % 10 == 0) P *= 1000.f;
    if (q == 1) P = Vec3(2.9e7f, 5, 3.1e7f);
    size_t best = 0;
    for (size_t i = 1; i < c.size(); ++i)
      if (glm::dot(c.positions[i] - P, c.positions[i] - P) < glm::dot(c.positions[best] - P, c.positions[best] - P))
        best = i;
    float v = -5;
    if (!lookup.Lookup(P, Vec3(0, 1, 0), 0, ch, &v).fallback) continue;
    ++fallbacks;
    ASSERT_EQ(v, c.channels[0][best]) << q;
  }
  EXPECT_GT(fallbacks, 100);
}

}  // namespace
}  // namespace shl

