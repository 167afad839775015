// The SIMD lane loops of wide gather bodies and normalize()
// (renderer/sl/gatherlanes.h) against the scalar loops they replace, bit for
// bit: every length through the four-lane blocks and their tails, random
// masks, inactive lanes left as they were, zero, NaN and infinite vectors,
// and a carried -0 that a masked lane must not turn into +0.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include "renderer/sl/gatherlanes.h"

namespace shl::sl {
namespace {

bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

std::vector<uint8_t> RandomMask(std::mt19937& rng, size_t n) {
  std::vector<uint8_t> m(n);
  for (uint8_t& b : m) b = uint8_t(rng() % 3 == 0 ? 0 : 1 + rng() % 200);  // any nonzero byte is set
  return m;
}

TEST(GatherLanes, NormalizeIsTheScalarNormalizeBitForBitAndLeavesInactivePoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-3, 3);
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t n = 1; n <= 19; ++n)
    for (int withMask = 0; withMask < 2; ++withMask) {
      std::vector<float> x(3 * n), out(3 * n), want(3 * n);
      for (float& v : x) v = u(rng);
      // Special points: zero, NaN, infinite, tiny (its squared length underflows to 0).
      if (n > 1) x[0] = x[1] = x[2] = 0;
      if (n > 2) x[3] = nan;
      if (n > 3) x[7] = inf;
      if (n > 4) x[9] = x[10] = x[11] = 1e-30f;
      for (size_t k = 0; k < out.size(); ++k) out[k] = want[k] = 100.f + float(k);  // sentinels
      const std::vector<uint8_t> mask = RandomMask(rng, n);
      const uint8_t* m = withMask ? mask.data() : nullptr;
      for (size_t i = 0; i < n; ++i) {
        if (m && !m[i]) continue;
        const glm::vec3 v(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
        const float l = glm::length(v);
        const glm::vec3 r = l > 0 ? v / l : glm::vec3(0);
        want[3 * i] = r.x, want[3 * i + 1] = r.y, want[3 * i + 2] = r.z;
      }
      NormalizeLanes(x.data(), out.data(), m, n);
      EXPECT_TRUE(SameBits(out, want)) << "n " << n << " mask " << withMask;
    }
}

TEST(GatherLanes, CarriedSumsAddInSampleOrderOnlyWhereTheMaskIsSet) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1, 1);
  for (size_t n = 1; n <= 11; ++n)
    for (size_t K = 1; K <= 6; ++K)
      for (int varying = 0; varying < 2; ++varying) {
        std::vector<float> r(n), want(n), y(varying ? K * n : 1);
        for (size_t i = 0; i < n; ++i) r[i] = want[i] = i % 3 == 0 ? -0.0f : u(rng) * 1e3f;
        for (float& v : y) v = u(rng);
        if (!varying) y[0] = n % 2 ? 1.0f : 0.1f;
        const std::vector<uint8_t> mask = RandomMask(rng, K * n);
        for (size_t k = 0; k < K; ++k)
          for (size_t i = 0; i < n; ++i)
            if (mask[k * n + i]) want[i] += y[varying ? k * n + i : 0];
        AddCarried(r.data(), y.data(), varying != 0, mask.data(), n, K);
        EXPECT_TRUE(SameBits(r, want)) << "n " << n << " K " << K << " varying " << varying;
      }
}

TEST(GatherLanes, AccumulatedTermsAddPointByPointInSampleOrder) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<float> u(-1, 1);
  for (size_t per : {size_t(16), size_t(3), size_t(1)})
    for (size_t n = 1; n <= 9; ++n)
      for (size_t K = 1; K <= 5; ++K) {
        std::vector<float> d(n * per), want, terms(K * n * per);
        for (size_t j = 0; j < d.size(); ++j) d[j] = j % 5 == 0 ? -0.0f : u(rng);
        for (float& t : terms) t = u(rng) * 1e-3f;
        want = d;
        const std::vector<uint8_t> mask = RandomMask(rng, K * n);
        for (size_t k = 0; k < K; ++k)
          for (size_t i = 0; i < n; ++i)
            if (mask[k * n + i])
              for (size_t e = 0; e < per; ++e) want[i * per + e] += terms[(k * n + i) * per + e];
        AddTerms(d.data(), terms.data(), mask.data(), n, K, per);
        EXPECT_TRUE(SameBits(d, want)) << "per " << per << " n " << n << " K " << K;
      }
}

TEST(GatherLanes, HitFlagsBecomeOnesAndZeros) {
  const std::vector<uint8_t> hit = {0, 1, 255, 0, 7};
  std::vector<float> lanes(hit.size(), -1);
  HitLanes(hit.data(), hit.size(), lanes.data());
  EXPECT_EQ(lanes, (std::vector<float>{0, 1, 1, 0, 1}));
}

}  // namespace
}  // namespace shl::sl
