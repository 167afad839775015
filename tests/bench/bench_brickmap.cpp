// Brick map speed: building from a 1M-point single-channel cloud, and
// lookups on a cached map against a baseline measured in the same run: a
// plain trilinear lookup into a dense float grid with the resolution of the
// level the lookups use.
//   build/tests/bench/bench_brickmap
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <barrier>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <random>
#include <thread>
#include <time.h>
#include <unistd.h>

#include "brickmap/brickmap.h"

namespace {

using namespace shl;

// 1M points on a sphere (radius 0.4) with a smooth field; the point radius
// puts them at level 5 (256 voxels across).
const PointSet& Cloud() {
  static const PointSet cloud = [] {
    PointSet s;
    s.name = "bench";
    s.channels = {{"unoccluded", ChannelType::Float}};
    const int n = 1 << 20;
    std::mt19937 rng(1);
    std::normal_distribution<float> g;
    for (int i = 0; i < n; ++i) {
      const Vec3 d = glm::normalize(Vec3(g(rng), g(rng), g(rng)));
      const Vec3 p = Vec3(0.5f) + 0.4f * d;
      s.positions.push_back(p);
      s.normals.push_back(d);
      s.radii.push_back(0.0016f);
      s.data.push_back(0.5f + 0.5f * std::sin(9 * p.x) * std::cos(7 * p.y) * std::sin(5 * p.z));
    }
    return s;
  }();
  return cloud;
}

void BM_Build1M(benchmark::State& state) {
  const PointSet& cloud = Cloud();
  uint64_t bricks = 0;
  for (auto _ : state) {
    auto map = BuildBrickMap(std::span<const PointSet>(&cloud, 1), {});
    if (!map) state.SkipWithError(map.message().c_str());
    bricks = map->nodes.size();
    benchmark::DoNotOptimize(map->nodes.data());
  }
  state.counters["points"] = double(cloud.Size());
  state.counters["bricks"] = double(bricks);
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(cloud.Size()));
}
BENCHMARK(BM_Build1M)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();

struct Fixture {
  std::unique_ptr<BrickMap> map;
  std::vector<Vec3> p, n;        // random order over the whole surface
  std::vector<Vec3> pc, nc;      // the same points in Z order (as coherent as a renderer's grids)
  float radius = 0;
  int level = 0;
  int res = 0;
  std::vector<float> dense;
};

Fixture& Cached() {
  static Fixture f = [] {
    Fixture f;
    const PointSet& cloud = Cloud();
    auto data = BuildBrickMap(std::span<const PointSet>(&cloud, 1), {});
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("shl_bench_" + std::to_string(getpid()) + ".bkm")).string();
    if (!data || !WriteBrickMap(path, *data)) std::abort();
    auto map = BrickMap::Open(path, {.cacheMB = 2048, .loadAll = true});
    std::filesystem::remove(path);
    if (!map) std::abort();
    f.map = std::move(*map);
    std::mt19937 rng(2);
    std::uniform_int_distribution<size_t> pick(0, cloud.Size() - 1);
    for (int i = 0; i < (1 << 16); ++i) {
      const size_t k = pick(rng);
      f.p.push_back(cloud.positions[k]);
      f.n.push_back(cloud.normals[k]);
    }
    std::vector<std::pair<uint64_t, size_t>> order;
    for (size_t i = 0; i < f.p.size(); ++i) {
      const Vec3 u = glm::clamp(f.p[i], 0.f, 1.f) * 1023.f;
      uint64_t key = 0;
      for (int b = 0; b < 10; ++b)
        key |= (uint64_t((uint32_t(u.x) >> b) & 1) << (3 * b)) | (uint64_t((uint32_t(u.y) >> b) & 1) << (3 * b + 1)) |
               (uint64_t((uint32_t(u.z) >> b) & 1) << (3 * b + 2));
      order.push_back({key, i});
    }
    std::sort(order.begin(), order.end());
    for (auto& [key, i] : order) {
      f.pc.push_back(f.p[i]);
      f.nc.push_back(f.n[i]);
    }
    f.radius = cloud.radii[0];
    f.level = f.map->Info().levels - 1;
    f.res = kBrickRes << f.level;
    f.dense.resize(size_t(f.res) * f.res * f.res);
    std::uniform_real_distribution<float> u;
    for (float& v : f.dense) v = u(rng);
    // Warm the cache.
    float v;
    for (size_t i = 0; i < f.p.size(); ++i) f.map->Lookup(f.p[i], f.n[i], f.radius, true, &v);
    return f;
  }();
  return f;
}

// CPU time of this thread: the machine is shared, wall time is not ours.
double ThreadSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

float DenseTrilinear(const Fixture& f, const BrickMapInfo& info, const Vec3& P) {
  const DVec3 u = (DVec3(P) - info.origin) / info.size * double(f.res) - 0.5;
  const DVec3 fl = glm::floor(u);
  const DVec3 t = u - fl;
  const int64_t r = f.res;
  float s = 0, w = 0;
  for (int c = 0; c < 8; ++c) {
    const int64_t x = int64_t(fl.x) + (c & 1), y = int64_t(fl.y) + ((c >> 1) & 1), z = int64_t(fl.z) + (c >> 2);
    if (x < 0 || y < 0 || z < 0 || x >= r || y >= r || z >= r) continue;
    const float wc = float(((c & 1) ? t.x : 1 - t.x) * ((c & 2) ? t.y : 1 - t.y) * ((c & 4) ? t.z : 1 - t.z));
    s += wc * f.dense[size_t((z * r + y) * r + x)];
    w += wc;
  }
  return w > 0 ? s / w : 0.f;
}

// One thread; both loops timed (thread CPU time) in the same iteration, so
// the ratio is insensitive to the machine's load.
void BM_LookupVsDense(benchmark::State& state) {
  Fixture& f = Cached();
  const BrickMapInfo& info = f.map->Info();
  const bool lerp = state.range(0) != 0;
  const float radius = state.range(1) ? f.radius : 0.f;
  const std::vector<Vec3>& P = state.range(2) ? f.pc : f.p;
  const std::vector<Vec3>& N = state.range(2) ? f.nc : f.n;
  double bkmSeconds = 0, refSeconds = 0, denseSeconds = 0;
  uint64_t lookups = 0;
  float sink = 0;
  auto lookupAll = [&] {
    for (size_t i = 0; i < P.size(); ++i) {
      float v;
      f.map->Lookup(P[i], N[i], radius, lerp, &v);
      sink += v;
    }
  };
  for (auto _ : state) {
    const double t0 = ThreadSeconds();
    lookupAll();
    const double t1 = ThreadSeconds();
    for (size_t i = 0; i < P.size(); ++i) sink += DenseTrilinear(f, info, P[i]);
    const double t2 = ThreadSeconds();
    f.map->SetLookupPath(BrickMap::LookupPath::Reference);  // the reference path, for the speed-up of the fast one
    lookupAll();
    f.map->SetLookupPath(BrickMap::LookupPath::Fast);
    const double t3 = ThreadSeconds();
    bkmSeconds += t1 - t0;
    denseSeconds += t2 - t1;
    refSeconds += t3 - t2;
    lookups += f.p.size();
  }
  benchmark::DoNotOptimize(sink);
  state.counters["bkm_Mlookups_per_s"] = double(lookups) / bkmSeconds * 1e-6;
  state.counters["ref_Mlookups_per_s"] = double(lookups) / refSeconds * 1e-6;
  state.counters["dense_Mlookups_per_s"] = double(lookups) / denseSeconds * 1e-6;
  state.counters["bkm_time_over_dense"] = bkmSeconds / denseSeconds;
  state.counters["ref_time_over_fast"] = refSeconds / bkmSeconds;
  state.counters["level"] = f.level;
}
BENCHMARK(BM_LookupVsDense)
    ->ArgNames({"lerp", "filter", "coherent"})
    ->Args({0, 1, 0})
    ->Args({1, 1, 0})
    ->Args({0, 0, 0})
    ->Args({0, 1, 1})
    ->Args({1, 1, 1})
    ->Args({0, 0, 1})
    ->Unit(benchmark::kMillisecond);

// Scaling of coherent lookups (trilinear, and with lerp as the thesis' light
// pass uses them) on the resident map: the same work (every query 4 times)
// on one thread, then split over two threads (each takes every other block
// of 256 queries), wall time, same iteration. Both runs use the same two
// worker threads, started and warmed (caches, per-thread brick slots) once,
// so neither side pays for thread start-up or cold caches.
void BM_LookupTwoThreads(benchmark::State& state) {
  Fixture& f = Cached();
  const std::vector<Vec3>& P = f.pc;
  const std::vector<Vec3>& N = f.nc;
  constexpr int kRepeat = 4;
  const bool lerp = state.range(0) != 0;
  auto work = [&](int part, int parts) {
    float s = 0;
    for (int r = 0; r < kRepeat; ++r)
      for (size_t b = size_t(part) * 256; b < P.size(); b += size_t(parts) * 256)
        for (size_t i = b; i < std::min(P.size(), b + 256); ++i) {
          float v;
          f.map->Lookup(P[i], N[i], f.radius, lerp, &v);
          s += v;
        }
    benchmark::DoNotOptimize(s);
  };
  enum Phase { kOne, kTwo, kQuit };
  std::atomic<int> phase{kTwo};
  std::barrier sync(3);  // two workers and this thread
  auto worker = [&](int id) {
    for (;;) {
      sync.arrive_and_wait();  // start of a phase
      const int ph = phase.load();
      if (ph == kQuit) return;
      if (ph == kTwo) work(id, 2);
      if (ph == kOne && id == 0) work(0, 1);
      sync.arrive_and_wait();  // end of the phase
    }
  };
  std::thread a(worker, 0), b(worker, 1);
  auto runPhase = [&](Phase ph) {
    phase.store(ph);
    sync.arrive_and_wait();
    const auto t0 = std::chrono::steady_clock::now();
    sync.arrive_and_wait();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  runPhase(kOne);  // warm-up
  runPhase(kTwo);
  double one = 0, two = 0;
  for (auto _ : state) {
    one += runPhase(kOne);
    two += runPhase(kTwo);
  }
  phase.store(kQuit);
  sync.arrive_and_wait();
  a.join();
  b.join();
  const double lookups = double(state.iterations()) * kRepeat * double(P.size());
  state.counters["one_thread_Mlookups_per_s"] = lookups / one * 1e-6;
  state.counters["two_threads_Mlookups_per_s"] = lookups / two * 1e-6;
  state.counters["speedup"] = one / two;
}
BENCHMARK(BM_LookupTwoThreads)->ArgName("lerp")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
