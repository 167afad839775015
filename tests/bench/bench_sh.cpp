// bench_sh: SH basis evaluation, rotation, irradiance and sample generation.
// Baselines are measured in the same run and the ratios printed at the end:
//   BM_ShEval/<impl>/<coefficients>, impl = thesis (listings 4.1-4.5, per
//   (l, m) with theta/phi, factorials and the Legendre recurrence), generic,
//   fast, fastBatch; items_per_second counts directions.
//   BM_ShRotate/<c> (ShRotateDirect from a 3x3 matrix), BM_ShRotateMatrix/<c>
//   (recurrence-built band matrices + apply), both vs
//   BM_ShRotateBaseline/<c> (multiply-add with precomputed band matrices);
//   BM_ShRotateMany/<c> vs BM_ShRotateApplyLoop/<c> (one rotation, 1024 vectors).
//   BM_ShIrradiance (9-coefficient E(n) = n^T M n), BM_ShSamples/<dist>/<r>x<c>.
// Before the timings it prints the float accuracy against double.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "shadeops/sh/basis.h"
#include "shadeops/sh/irradiance.h"
#include "shadeops/sh/rotation.h"
#include "shadeops/sh/sampling.h"
#include "tests/unit/sh/thesis_sh.h"

namespace {

using namespace shl;

constexpr int kDirs = 1024;

struct Directions {
  std::vector<Vec3> v;
  std::vector<float> x, y, z;
  std::vector<double> theta, phi;  // the thesis' inputs, precomputed
  Directions() {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(0, 1);
    for (int k = 0; k < kDirs; ++k) {
      const DVec3 d = DirectionFromSpherical(std::acos(2 * u(rng) - 1), 2 * kPi * u(rng));
      v.emplace_back(d);
      x.push_back(float(d.x));
      y.push_back(float(d.y));
      z.push_back(float(d.z));
      theta.push_back(std::acos(double(z.back())));
      phi.push_back(std::atan2(double(y.back()), double(x.back())));
    }
  }
};
const Directions& Dirs() {
  static const Directions d;
  return d;
}

int BandsOf(int coefficients) { return int(std::lround(std::sqrt(double(coefficients)))); }

void EvalThesis(benchmark::State& state, int coefficients) {
  const int bands = BandsOf(coefficients);
  const Directions& d = Dirs();
  std::vector<double> out(coefficients);
  for (auto _ : state) {
    for (int k = 0; k < kDirs; ++k) {
      // The thesis evaluates from (theta, phi); they are precomputed so the
      // baseline is listing 4.1's work alone (a conservative ratio).
      const double theta = d.theta[k], phi = d.phi[k];
      for (int l = 0; l < bands; ++l)
        for (int m = -l; m <= l; ++m) out[l * (l + 1) + m] = thesis::SphericalHarmonic(l, m, theta, phi);
      benchmark::DoNotOptimize(out.data());
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kDirs);
}

void EvalGenericBench(benchmark::State& state, int coefficients) {
  const int bands = BandsOf(coefficients);
  const Directions& d = Dirs();
  std::vector<float> out(coefficients);
  for (auto _ : state) {
    for (int k = 0; k < kDirs; ++k) {
      ShEvalGeneric(bands, d.v[k], out.data());
      benchmark::DoNotOptimize(out.data());
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kDirs);
}

void EvalFastBench(benchmark::State& state, int coefficients) {
  const int bands = BandsOf(coefficients);
  const Directions& d = Dirs();
  std::vector<float> out(coefficients);
  for (auto _ : state) {
    for (int k = 0; k < kDirs; ++k) {
      ShEvalFast(bands, d.v[k], out.data());
      benchmark::DoNotOptimize(out.data());
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kDirs);
}

void EvalFastBatchBench(benchmark::State& state, int coefficients) {
  const int bands = BandsOf(coefficients);
  const Directions& d = Dirs();
  std::vector<float> out(size_t(coefficients) * 16);
  for (auto _ : state) {
    for (int k = 0; k < kDirs; k += 16) {
      ShEvalFastBatch(bands, 16, &d.x[k], &d.y[k], &d.z[k], out.data());
      benchmark::DoNotOptimize(out.data());
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kDirs);
}

std::vector<DMat3> RandomRotations() {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<DMat3> r;
  for (int i = 0; i < 64; ++i)
    r.push_back(DMat3(glm::rotate(DMat4(1.0), 3 * u(rng), glm::normalize(DVec3(u(rng), u(rng), u(rng) + 1e-3)))));
  return r;
}

void RotateBench(benchmark::State& state, int coefficients) {
  const int bands = BandsOf(coefficients);
  const std::vector<DMat3> rots = RandomRotations();
  std::vector<float> in(coefficients, 0.5f), out(coefficients);
  size_t i = 0;
  for (auto _ : state) {
    ShRotateDirect(bands, rots[i++ & 63], in.data(), out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
}

// Building all band matrices by the Ivanic-Ruedenberg recurrence + applying.
void RotateMatrixBench(benchmark::State& state, int coefficients) {
  const int bands = BandsOf(coefficients);
  const std::vector<DMat3> rots = RandomRotations();
  std::vector<float> in(coefficients, 0.5f), out(coefficients);
  ShRotation rot;
  size_t i = 0;
  for (auto _ : state) {
    rot.Build(bands, rots[i++ & 63]);
    rot.Apply(in.data(), out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
}

// A plain multiply-add with band matrices computed beforehand (row-major per
// band, as any SH library stores them).
void RotateBaselineBench(benchmark::State& state, int coefficients) {
  const int bands = BandsOf(coefficients);
  const std::vector<DMat3> rots = RandomRotations();
  std::vector<std::vector<float>> mats;
  for (const DMat3& r : rots) {
    ShRotation rot(bands, r);
    std::vector<float> m;
    for (int l = 0; l < bands; ++l)
      for (int j = 0; j < (2 * l + 1) * (2 * l + 1); ++j) m.push_back(float(rot.Band(l)[j]));
    mats.push_back(std::move(m));
  }
  std::vector<float> in(coefficients, 0.5f), out(coefficients);
  size_t i = 0;
  for (auto _ : state) {
    const float* m = mats[i++ & 63].data();
    for (int l = 0; l < bands; ++l) {
      const int s = 2 * l + 1, base = l * l;
      for (int r = 0; r < s; ++r) {
        float sum = 0;
        for (int c = 0; c < s; ++c) sum += m[r * s + c] * in[base + c];
        out[base + r] = sum;
      }
      m += s * s;
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
}

// One rotation applied to 1024 float vectors: ShRotation::ApplyMany (8 at
// a time) against a loop of Apply; items count vectors.
constexpr size_t kManyVectors = 1024;
void RotateManyBench(benchmark::State& state, int coefficients, bool batched) {
  const ShRotation rot(BandsOf(coefficients), RandomRotations()[0]);
  std::vector<float> in(kManyVectors * coefficients, 0.5f), out(in.size());
  for (auto _ : state) {
    if (batched) {
      rot.ApplyMany(kManyVectors, in.data(), out.data());
    } else {
      for (size_t k = 0; k < kManyVectors; ++k)
        rot.Apply(&in[k * coefficients], &out[k * coefficients]);
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * int64_t(kManyVectors));
}

void IrradianceBench(benchmark::State& state) {
  float L[9] = {1.f, 0.2f, 0.3f, -0.1f, 0.05f, 0.02f, -0.04f, 0.03f, 0.01f};
  const Mat4 m = ShIrradianceMatrix(L);
  const Directions& d = Dirs();
  for (auto _ : state) {
    float sum = 0;
    for (int k = 0; k < kDirs; ++k) sum += ShIrradiance(m, d.v[k]);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * kDirs);
}

void SamplesBench(benchmark::State& state, SampleDistribution dist, int n) {
  SampleOptions o;
  o.distribution = dist;
  std::vector<Vec3> out;
  for (auto _ : state) {
    GenerateSamplesInto(n, n, o, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * int64_t(n) * n);
}

// Records items_per_second per benchmark name for the ratio table: the
// median when there are repetitions (--benchmark_repetitions), else the run.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> rate;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      auto it = r.counters.find("items_per_second");
      if (it == r.counters.end()) continue;
      const std::string name = r.run_name.str();
      if (r.run_type == Run::RT_Iteration && !medians_.count(name)) {
        rate[name] = it->second.value;
      } else if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") {
        rate[name] = it->second.value;
        medians_.insert(name);
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }

 private:
  std::set<std::string> medians_;
};

void PrintAccuracy() {
  const Directions& d = Dirs();
  std::printf("SH float accuracy vs double reference (max abs error over %d directions):\n", kDirs);
  for (int coeffs : {9, 16, 64}) {
    const int bands = BandsOf(coeffs);
    std::vector<float> fast(coeffs), gen(coeffs), batch(size_t(coeffs) * kDirs);
    std::vector<double> ref(coeffs);
    ShEvalFastBatch(bands, kDirs, d.x.data(), d.y.data(), d.z.data(), batch.data());
    double eFast = 0, eGen = 0, eBatch = 0;
    for (int k = 0; k < kDirs; ++k) {
      ShEvalFast(bands, d.v[k], fast.data());
      ShEvalGeneric(bands, d.v[k], gen.data());
      ShEvalGeneric(bands, DVec3(d.v[k]), ref.data());
      for (int i = 0; i < coeffs; ++i) {
        eFast = std::max(eFast, std::abs(fast[i] - ref[i]));
        eGen = std::max(eGen, std::abs(gen[i] - ref[i]));
        eBatch = std::max(eBatch, std::abs(batch[size_t(i) * kDirs + k] - ref[i]));
      }
    }
    std::printf("  %2d coefficients: generic %.2e  fast %.2e  fastBatch %.2e\n", coeffs, eGen, eFast,
                eBatch);
  }
  std::printf("fastBatch kernel dispatched to: %s\n\n", ShEvalFastBatchIsa());
}

}  // namespace

int main(int argc, char** argv) {
  for (int c : {9, 16, 64}) {
    const std::string n = std::to_string(c);
    benchmark::RegisterBenchmark(("BM_ShEval/thesis/" + n).c_str(), EvalThesis, c);
    benchmark::RegisterBenchmark(("BM_ShEval/generic/" + n).c_str(), EvalGenericBench, c);
    benchmark::RegisterBenchmark(("BM_ShEval/fast/" + n).c_str(), EvalFastBench, c);
    benchmark::RegisterBenchmark(("BM_ShEval/fastBatch/" + n).c_str(), EvalFastBatchBench, c);
  }
  for (int c : {9, 16, 64}) {
    benchmark::RegisterBenchmark(("BM_ShRotate/" + std::to_string(c)).c_str(), RotateBench, c);
    benchmark::RegisterBenchmark(("BM_ShRotateBaseline/" + std::to_string(c)).c_str(),
                                 RotateBaselineBench, c);
    benchmark::RegisterBenchmark(("BM_ShRotateMatrix/" + std::to_string(c)).c_str(),
                                 RotateMatrixBench, c);
    benchmark::RegisterBenchmark(("BM_ShRotateMany/" + std::to_string(c)).c_str(),
                                 RotateManyBench, c, true);
    benchmark::RegisterBenchmark(("BM_ShRotateApplyLoop/" + std::to_string(c)).c_str(),
                                 RotateManyBench, c, false);
  }
  benchmark::RegisterBenchmark("BM_ShIrradiance", IrradianceBench);
  for (SampleDistribution dist :
       {SampleDistribution::Stratified, SampleDistribution::Hammersley, SampleDistribution::Halton})
    for (int n : {32, 64, 128})
      benchmark::RegisterBenchmark(("BM_ShSamples/" + std::string(SampleDistributionName(dist)) + "/" +
                                    std::to_string(n) + "x" + std::to_string(n))
                                       .c_str(),
                                   SamplesBench, dist, n);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  PrintAccuracy();
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  auto ratio = [&](const std::string& a, const std::string& b) {
    auto ia = reporter.rate.find(a), ib = reporter.rate.find(b);
    return ia != reporter.rate.end() && ib != reporter.rate.end() && ib->second > 0
               ? ia->second / ib->second
               : 0.0;
  };
  std::printf("\nBasis evaluation, directions/s relative to the thesis listing (same run):\n");
  for (int c : {9, 16, 64}) {
    const std::string n = std::to_string(c), t = "BM_ShEval/thesis/" + n;
    if (!reporter.rate.count(t)) continue;  // filtered out
    std::printf("  %2d coefficients:", c);
    for (const char* impl : {"generic", "fast", "fastBatch"})
      if (reporter.rate.count("BM_ShEval/" + std::string(impl) + "/" + n))
        std::printf("  %s %6.1fx", impl, ratio("BM_ShEval/" + std::string(impl) + "/" + n, t));
    std::printf("\n");
  }
  std::printf("Rotation from a 3x3 matrix, time relative to precomputed multiply-add:\n");
  for (int c : {9, 16, 64}) {
    const std::string n = std::to_string(c);
    if (!reporter.rate.count("BM_ShRotateBaseline/" + n)) continue;
    std::printf("  %2d coefficients: direct %.2fx", c,
                ratio("BM_ShRotateBaseline/" + n, "BM_ShRotate/" + n));
    if (reporter.rate.count("BM_ShRotateMatrix/" + n))
      std::printf("  band matrices %.2fx", ratio("BM_ShRotateBaseline/" + n, "BM_ShRotateMatrix/" + n));
    std::printf("\n");
  }
  for (int c : {9, 16, 64}) {
    const std::string n = std::to_string(c);
    if (!reporter.rate.count("BM_ShRotateMany/" + n)) continue;
    std::printf("  %2d coefficients: ApplyMany %.2fx the vectors/s of an Apply loop\n", c,
                ratio("BM_ShRotateMany/" + n, "BM_ShRotateApplyLoop/" + n));
  }
  if (auto it = reporter.rate.find("BM_ShIrradiance"); it != reporter.rate.end())
    std::printf("Irradiance E(n) = n^T M n: %.2f ns per normal\n", 1e9 / it->second);
  benchmark::Shutdown();
  return 0;
}
