#include "shadeops/sh/sampling.h"

#include <cmath>
#include <string>

#include "util/random.h"

namespace shl {

namespace {

bool IsPrime(int p) {
  if (p < 2) return false;
  for (int d = 2; d * d <= p; ++d)
    if (p % d == 0) return false;
  return true;
}

double Wrap(double v) { return v - std::floor(v); }

}  // namespace

double RadicalInverse(uint64_t k, int base) {
  if (base == 2) {
    // Base 2 is a bit reversal: exact and branch free.
    k = (k << 32) | (k >> 32);
    k = ((k & 0x0000ffff0000ffffull) << 16) | ((k >> 16) & 0x0000ffff0000ffffull);
    k = ((k & 0x00ff00ff00ff00ffull) << 8) | ((k >> 8) & 0x00ff00ff00ff00ffull);
    k = ((k & 0x0f0f0f0f0f0f0f0full) << 4) | ((k >> 4) & 0x0f0f0f0f0f0f0f0full);
    k = ((k & 0x3333333333333333ull) << 2) | ((k >> 2) & 0x3333333333333333ull);
    k = ((k & 0x5555555555555555ull) << 1) | ((k >> 1) & 0x5555555555555555ull);
    return double(k >> 11) * 0x1.0p-53;
  }
  const double inv = 1.0 / base;
  double scale = inv, result = 0;
  while (k) {
    result += double(k % uint64_t(base)) * scale;
    k /= uint64_t(base);
    scale *= inv;
  }
  return result;
}

Vec3 SquareToSphere(double u, double v, SampleDomain domain) {
  const double phi = 2 * kPi * u;
  const double z = domain == SampleDomain::Sphere ? 2 * v - 1 : v;
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  return Vec3(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
}

double SampleWeight(SampleDomain domain, size_t n) {
  return (domain == SampleDomain::Sphere ? 4 * kPi : 2 * kPi) / double(n);
}

void GenerateSamplesInto(int rows, int cols, const SampleOptions& o, std::vector<Vec3>& out) {
  const size_t n = size_t(rows) * size_t(cols);
  out.resize(n);
  SplitMix64 rng{o.seed * 0x2545f4914f6cdd1dull + 0x1234567ull};
  switch (o.distribution) {
    case SampleDistribution::Stratified: {
      // Eq. 4.1: one jittered sample per cell of a rows x cols grid in
      // (z, phi), which is the thesis' (theta = acos(2u-1), phi = 2pi v).
      size_t k = 0;
      for (int i = 0; i < rows; ++i)
        for (int j = 0; j < cols; ++j) {
          const double v = (i + rng.Uniform()) / rows;
          const double u = (j + rng.Uniform()) / cols;
          out[k++] = SquareToSphere(u, v, o.domain);
        }
      break;
    }
    case SampleDistribution::Hammersley: {
      // Eq. 4.5/4.6: phi from k/n, z from Phi_2(k), both shifted by half a
      // step (1/2n) so the point set is the midpoint rule in each coordinate:
      // the unshifted set always includes the pole z = -1 and integrates
      // with an O(1/n) bias.
      const double du = o.seed ? rng.Uniform() : 0.0, dv = o.seed ? rng.Uniform() : 0.0;
      for (size_t k = 0; k < n; ++k)
        out[k] = SquareToSphere(Wrap((k + 0.5) / double(n) + du),
                                Wrap(RadicalInverse(k, 2) + 0.5 / double(n) + dv), o.domain);
      break;
    }
    case SampleDistribution::Halton: {
      // Eq. 4.7/4.8: (Phi_p1(k), Phi_p2(k)) -> (phi, z); index from 1 so the
      // first point is not the degenerate (0, 0).
      const double du = o.seed ? rng.Uniform() : 0.0, dv = o.seed ? rng.Uniform() : 0.0;
      for (size_t k = 0; k < n; ++k)
        out[k] = SquareToSphere(Wrap(RadicalInverse(k + 1, o.haltonBase1) + du),
                                Wrap(RadicalInverse(k + 1, o.haltonBase2) + dv), o.domain);
      break;
    }
  }
}

Expected<std::vector<Vec3>> GenerateSamples(int rows, int cols, const SampleOptions& o) {
  if (rows < 1 || cols < 1 || int64_t(rows) * cols > (int64_t(1) << 28))
    return MakeError("sample grid " + std::to_string(rows) + "x" + std::to_string(cols) +
                     " out of range (1..2^28 samples)");
  if (o.distribution == SampleDistribution::Halton &&
      (!IsPrime(o.haltonBase1) || !IsPrime(o.haltonBase2) || o.haltonBase1 == o.haltonBase2))
    return MakeError("Halton bases " + std::to_string(o.haltonBase1) + " and " +
                     std::to_string(o.haltonBase2) + " must be two distinct primes");
  std::vector<Vec3> out;
  GenerateSamplesInto(rows, cols, o, out);
  return out;
}

Expected<SampleDistribution> ParseSampleDistribution(std::string_view name) {
  if (name == "stratified" || name == "jittered") return SampleDistribution::Stratified;
  if (name == "hammersley") return SampleDistribution::Hammersley;
  if (name == "halton") return SampleDistribution::Halton;
  return MakeError("unknown sample distribution '" + std::string(name) +
                   "' (use stratified, hammersley or halton)");
}

std::string_view SampleDistributionName(SampleDistribution d) {
  switch (d) {
    case SampleDistribution::Stratified: return "stratified";
    case SampleDistribution::Hammersley: return "hammersley";
    case SampleDistribution::Halton: return "halton";
  }
  return "?";
}

}  // namespace shl
