// RIB parsing speed on numeric-heavy input: a generated PointsPolygons mesh
// (~30 MB of ASCII RIB) parsed into a target that ignores everything, next
// to plain reading of the same file (the baseline, same run). Goal: at least
// 50 MB/s of ASCII RIB on one core.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "renderer/ri/parser.h"
#include "renderer/ri/writer.h"

namespace {

using namespace shl::ri;

// An n x n grid of quads with P, N and st, written like exporters do.
std::string MakeMeshRib(int n) {
  std::string s = "##RenderMan RIB\nWorldBegin\nAttributeBegin\nPointsPolygons [";
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.01f, 0.01f);
  char buf[64];
  for (int i = 0; i < n * n; ++i) s += i ? " 4" : "4";
  s += "] [";
  int v = n + 1;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      int a = y * v + x;
      std::snprintf(buf, sizeof buf, "%d %d %d %d ", a, a + 1, a + v + 1, a + v);
      s += buf;
    }
  s += "]\n\"P\" [";
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) {
      std::snprintf(buf, sizeof buf, "%.6g %.6g %.6g ", x / float(n) + jitter(rng), y / float(n) + jitter(rng),
                    jitter(rng));
      s += buf;
    }
  s += "]\n\"N\" [";
  for (int i = 0; i < v * v; ++i) {
    std::snprintf(buf, sizeof buf, "%.6g %.6g 1 ", jitter(rng), jitter(rng));
    s += buf;
  }
  s += "]\n\"st\" [";
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) {
      std::snprintf(buf, sizeof buf, "%.6g %.6g ", x / float(n), y / float(n));
      s += buf;
    }
  s += "]\nAttributeEnd\nWorldEnd\n";
  return s;
}

struct Fixture {
  std::string ascii, binary, path;
  Fixture() {
    ascii = MakeMeshRib(700);
    path = (std::filesystem::temp_directory_path() / ("bench_ri_" + std::to_string(::getpid()) + ".rib")).string();
    std::ofstream(path, std::ios::binary) << ascii;
    RibWriter w(&binary, WriterOptions{true, false, true});
    if (!ParseRibString(ascii, w).ok() || !w.Close().ok()) std::abort();
  }
  ~Fixture() { std::filesystem::remove(path); }
};

Fixture& Data() {
  static Fixture f;
  return f;
}

class NullTarget : public RiTarget {};

double PlainReadSeconds() {
  static double best = [] {
    double b = 1e9;
    for (int k = 0; k < 3; ++k) {
      auto t0 = std::chrono::steady_clock::now();
      auto bytes = ReadRibBytes(Data().path);
      benchmark::DoNotOptimize(bytes);
      b = std::min(b, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return b;
  }();
  return best;
}

void BM_PlainRead(benchmark::State& state) {
  Data();  // generate the input outside the timed loop
  for (auto _ : state) {
    auto bytes = ReadRibBytes(Data().path);
    benchmark::DoNotOptimize(bytes);
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(Data().ascii.size()));
}

void BM_ParseAsciiFile(benchmark::State& state) {
  NullTarget t;
  double read = PlainReadSeconds();
  auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state)
    if (!ParseRibFile(Data().path, t).ok()) state.SkipWithError("parse failed");
  double per = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / state.iterations();
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(Data().ascii.size()));
  state.counters["x_plain_read"] = per / read;  // parse time / plain read time
  state.counters["input_MB"] = double(Data().ascii.size()) / 1e6;
}

void BM_ParseBinary(benchmark::State& state) {
  NullTarget t;
  for (auto _ : state)
    if (!ParseRibString(Data().binary, t).ok()) state.SkipWithError("parse failed");
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(Data().binary.size()));
}

void BM_WriteAscii(benchmark::State& state) {
  for (auto _ : state) {
    std::string out;
    RibWriter w(&out);
    if (!ParseRibString(Data().binary, w).ok() || !w.Close().ok()) state.SkipWithError("write failed");
    benchmark::DoNotOptimize(out);
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(Data().ascii.size()));
}

BENCHMARK(BM_PlainRead)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParseAsciiFile)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParseBinary)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteAscii)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
