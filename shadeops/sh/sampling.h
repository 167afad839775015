// Sample sets on the unit sphere and the +z hemisphere (thesis 4.1.2.1):
// stratified-jittered (eq. 4.1: theta = acos(2u-1), phi = 2pi v, jittered per
// grid cell), Hammersley (eq. 4.5/4.6: (k/n, Phi_2(k)) -> (phi, z), both shifted by
// 1/2n to the cell midpoints) and
// Halton (eq. 4.7/4.8: (Phi_p1(k), Phi_p2(k)), default bases 2 and 7 as in
// the thesis' table 4.1). All map the unit square to (phi, z) by the
// area-preserving cylindrical projection, so each sample stands for the same
// solid angle: 4pi/n on the sphere, 2pi/n on the hemisphere. Deterministic
// for a given seed: seed 0 gives the plain sequences (Hammersley/Halton) and
// a fixed jitter; other seeds jitter differently (stratified) or apply a
// Cranley-Patterson shift (Hammersley/Halton). Thread safe, no global state.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "util/error.h"
#include "util/math.h"

namespace shl {

enum class SampleDistribution { Stratified, Hammersley, Halton };
enum class SampleDomain { Sphere, Hemisphere };

struct SampleOptions {
  SampleDistribution distribution = SampleDistribution::Hammersley;
  SampleDomain domain = SampleDomain::Sphere;
  uint64_t seed = 0;
  int haltonBase1 = 2;  // Halton only; must be distinct primes
  int haltonBase2 = 7;
};

// A sample set of rows x cols directions (the thesis' "32x32"); the
// stratified grid has `rows` strata in z and `cols` in phi.
Expected<std::vector<Vec3>> GenerateSamples(int rows, int cols, const SampleOptions& options = {});
// Same, unchecked (rows, cols >= 1; Halton bases >= 2), writing into out.
void GenerateSamplesInto(int rows, int cols, const SampleOptions& options, std::vector<Vec3>& out);

// Solid angle each sample of the domain stands for: 4pi/n or 2pi/n.
double SampleWeight(SampleDomain domain, size_t n);

// Radical inverse Phi_p(k) of eq. 4.3.
double RadicalInverse(uint64_t k, int base);

// Area-preserving map of the unit square to the sphere/hemisphere:
// phi = 2pi u, z = 2v-1 (sphere) or v (hemisphere).
Vec3 SquareToSphere(double u, double v, SampleDomain domain);

// Parses "stratified" / "jittered", "hammersley", "halton".
Expected<SampleDistribution> ParseSampleDistribution(std::string_view name);
std::string_view SampleDistributionName(SampleDistribution d);

}  // namespace shl
