// Point-based occlusion lookups per second (pointbased/): a ground square of
// 160,000 disks with a sphere of 40,000 disks resting on it (the shape of
// tests/data/pointbased), shaded at points of the ground around the sphere,
// for a few maxsolidangle values. The counter points/s is per CPU second of
// one thread; disks and clusters are those drawn per point.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "pointbased/pointbased.h"

namespace {

using namespace shl;
using namespace shl::pointbased;

const SurfelTree& Scene() {
  static const SurfelTree tree = [] {
    std::vector<Surfel> s;
    const int k = 400;
    const float h = 2.0f / k;
    for (int j = 0; j < k; ++j)
      for (int i = 0; i < k; ++i)
        s.push_back({Vec3(-1 + (float(i) + 0.5f) * h, -1 + (float(j) + 0.5f) * h, 0), Vec3(0, 0, 1), h * h, Vec3(1)});
    // A sphere of radius 0.3 at (0, 0, 0.3): a Fibonacci lattice of equal disks.
    const int m = 40000;
    const float r = 0.3f, area = 4 * kPiF * r * r / m;
    for (int i = 0; i < m; ++i) {
      const float z = 1 - 2 * (float(i) + 0.5f) / m, phi = float(i) * 2.39996323f;
      const Vec3 n(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
      s.push_back({Vec3(0, 0, r) + r * n, n, area, Vec3(1, 0.2f, 0.2f)});
    }
    return SurfelTree::Build(std::move(s));
  }();
  return tree;
}

// Points per CPU second, disks and clusters drawn per point.
void Report(benchmark::State& state, const PointBasedCounts& counts, double occlusion) {
  const double n = double(counts.points);
  state.counters["points/s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["disks"] = double(counts.disks) / n;
  state.counters["clusters"] = double(counts.clusters) / n;
  state.counters["mean occlusion"] = occlusion / n;
}

// The benchmark's argument is maxsolidangle in thousandths.
PointBasedOptions OptionsOf(const benchmark::State& state) {
  PointBasedOptions o;
  o.maxSolidAngle = float(state.range(0)) / 1000;
  return o;
}

void BM_Occlusion(benchmark::State& state) {
  const SurfelTree& tree = Scene();
  PointBasedShader shader(OptionsOf(state));
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> uni(-0.9f, 0.9f);
  double occlusion = 0;
  for (auto _ : state) {
    const PointBasedResult r = shader.Shade(tree, Vec3(uni(rng), uni(rng), 0), Vec3(0, 0, 1));
    occlusion += r.occlusion;
    benchmark::DoNotOptimize(r);
  }
  Report(state, shader.counts(), occlusion);
}
BENCHMARK(BM_Occlusion)->Arg(200)->Arg(50)->Arg(10)->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);

// The same lookups a grid at a time, as shrender makes them: 16 x 16 points
// 1/200 apart (a micropolygon of a 400-pixel view of the ground) around a
// random place, shaded together (ShadeMany).
void BM_OcclusionGrid(benchmark::State& state) {
  const SurfelTree& tree = Scene();
  PointBasedShader shader(OptionsOf(state));
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> uni(-0.85f, 0.85f);
  std::vector<Vec3> P(256), N(256, Vec3(0, 0, 1));
  std::vector<PointBasedResult> out(256);
  double occlusion = 0;
  for (auto _ : state) {
    const Vec3 corner(uni(rng), uni(rng), 0);
    for (int k = 0; k < 256; ++k) P[size_t(k)] = corner + Vec3(float(k % 16), float(k / 16), 0) / 200.0f;
    shader.ShadeMany(tree, P.data(), N.data(), P.size(), out.data());
    for (const PointBasedResult& r : out) occlusion += r.occlusion;
  }
  Report(state, shader.counts(), occlusion);
}
BENCHMARK(BM_OcclusionGrid)->Arg(200)->Arg(50)->Arg(10)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
