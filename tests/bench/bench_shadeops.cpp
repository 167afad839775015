// ns per shading point of shadeop_sh calls on 256-point grids through the
// plugin host, next to the same computation written directly in C++ in the
// same run. The ratio host/direct is the cost of the plugin interface.
//   build/tests/bench/bench_shadeops
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "shadeops/host/shadeophost.h"
#include "shadeops/sh/basis.h"
#include "shadeops/sh/projection.h"

namespace shl::shadeop {
namespace {

constexpr int kGrid = 256;

struct Data {
  std::vector<float> coeffs, dirs, result, l, m, theta, phi;
  std::vector<uint8_t> halfMask;
  Data() : coeffs(kGrid * 16), dirs(kGrid * 3), result(kGrid), l(kGrid), m(kGrid), theta(kGrid), phi(kGrid),
           halfMask(kGrid) {
    for (int p = 0; p < kGrid; ++p) {
      for (int i = 0; i < 16; ++i) coeffs[p * 16 + i] = std::sin(0.1f * p + i);
      const float z = std::cos(0.37f * p), s = std::sqrt(1 - z * z), ph = 0.91f * p;
      dirs[p * 3] = s * std::cos(ph);
      dirs[p * 3 + 1] = s * std::sin(ph);
      dirs[p * 3 + 2] = z;
      l[p] = float((p / 7) % 4);
      m[p] = float(p % (2 * int(l[p]) + 1)) - l[p];
      theta[p] = std::acos(z);
      phi[p] = ph;
      halfMask[p] = p % 2;
    }
  }
};

PluginHost& Host() {
  static PluginHost host({SHL_DSO_DIR});
  return host;
}
std::vector<Plugin*> Plugins() {
  static Plugin* p = *Host().LoadPlugin("shadeop_sh");
  return {p};
}
void PerPoint(benchmark::State& state, int points) {
  state.counters["ns/point"] = benchmark::Counter(double(state.iterations()) * points * 1e-9,
                                                  benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_ShOcclusionDirect(benchmark::State& state) {
  Data d;
  for (auto _ : state) {
    for (int p = 0; p < kGrid; ++p) {
      const Vec3 dir = glm::normalize(Vec3(d.dirs[p * 3], d.dirs[p * 3 + 1], d.dirs[p * 3 + 2]));
      d.result[p] = ShReconstruct(4, &d.coeffs[p * 16], dir);
    }
    benchmark::DoNotOptimize(d.result.data());
  }
  PerPoint(state, kGrid);
}

void BM_ShOcclusionHost(benchmark::State& state) {
  Data d;
  auto f = Host().Resolve("shOcclusion", std::vector<ArgType>{{ValueType::Float, true, 16}, {ValueType::Vector}},
                          Plugins());
  std::vector<GridArg> args(3);
  args[0] = {ValueType::Float, false, 0, true, true, d.result.data()};
  args[1] = {ValueType::Float, true, 16, true, false, d.coeffs.data()};
  args[2] = {ValueType::Vector, false, 0, true, false, d.dirs.data()};
  const bool masked = state.range(0);
  for (auto _ : state) {
    Status s = Host().Call(*f, {kGrid, masked ? d.halfMask.data() : nullptr}, args);
    benchmark::DoNotOptimize(s);
  }
  PerPoint(state, masked ? kGrid / 2 : kGrid);
}

void BM_ShadeopSHDirect(benchmark::State& state) {
  Data d;
  for (auto _ : state) {
    for (int p = 0; p < kGrid; ++p) d.result[p] = float(ShBasis(int(d.l[p]), int(d.m[p]), d.theta[p], d.phi[p]));
    benchmark::DoNotOptimize(d.result.data());
  }
  PerPoint(state, kGrid);
}

// range(0): 0 = iterator API (one call per grid), 1 = classic table (per point)
void BM_ShadeopSHHost(benchmark::State& state) {
  Data d;
  const bool classic = state.range(0);
  Expected<Resolved> f = classic ? Host().Resolve("shadeop_SH", std::vector<ArgType>(4, ArgType{}), {})
                                 : Host().Resolve("shadeop_SH", std::vector<ArgType>(4, ArgType{}), Plugins());
  if (!f || (f->iface == Interface::Classic) != classic) {
    state.SkipWithError("wrong interface resolved");
    return;
  }
  std::vector<GridArg> args(5);
  float* data[5] = {d.result.data(), d.l.data(), d.m.data(), d.theta.data(), d.phi.data()};
  for (int i = 0; i < 5; ++i) args[i] = {ValueType::Float, false, 0, true, i == 0, data[i]};
  for (auto _ : state) {
    Status s = Host().Call(*f, {kGrid, nullptr}, args);
    benchmark::DoNotOptimize(s);
  }
  PerPoint(state, kGrid);
}

// The fixed cost of one Call: a one-point grid.
void BM_CallOverhead(benchmark::State& state) {
  Data d;
  auto f = Host().Resolve("shOcclusion", std::vector<ArgType>{{ValueType::Float, true, 16}, {ValueType::Vector}},
                          Plugins());
  std::vector<GridArg> args(3);
  args[0] = {ValueType::Float, false, 0, true, true, d.result.data()};
  args[1] = {ValueType::Float, true, 16, true, false, d.coeffs.data()};
  args[2] = {ValueType::Vector, false, 0, true, false, d.dirs.data()};
  for (auto _ : state) {
    Status s = Host().Call(*f, {1, nullptr}, args);
    benchmark::DoNotOptimize(s);
  }
}

BENCHMARK(BM_CallOverhead);
BENCHMARK(BM_ShOcclusionDirect);
BENCHMARK(BM_ShOcclusionHost)->Arg(0)->Arg(1);
BENCHMARK(BM_ShadeopSHDirect);
BENCHMARK(BM_ShadeopSHHost)->Arg(0)->Arg(1);

}  // namespace
}  // namespace shl::shadeop

BENCHMARK_MAIN();
