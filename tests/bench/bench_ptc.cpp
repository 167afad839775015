// .ptc throughput for a 16-coefficient cloud of 1M points (84 bytes a
// record, ~84 MB), next to a plain file copy of the same bytes measured in
// the same run. Goal: >= 1M points/s per core for reading and writing.
// Prints a summary of MB/s, points/s and the ratio to the copy at the end.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "ptc/ptcfile.h"

namespace {

using namespace shl;
constexpr int kPoints = 1000000;
constexpr int kCoeffs = 16;

std::string Temp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("shl_bench_ptc_" + std::to_string(getpid()) + "_" + name)).string();
}

PtcHeader CoeffHeader() {
  PtcHeader h;
  for (int i = 0; i < kCoeffs; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "coeff_%02d", i);
    (void)h.AddVariable(PtcType::Float, name);
  }
  return h;
}

// Best seconds per run of each benchmark, for the summary.
std::map<std::string, double> best;
void Record(const std::string& name, double seconds) {
  auto it = best.find(name);
  if (it == best.end() || seconds < it->second) best[name] = seconds;
}

void WriteCloud(const std::string& path, bool gzip) {
  auto w = PtcWriter::Create(path, CoeffHeader(), {0, gzip, 1});
  if (!w) std::abort();
  float p[3], n[3] = {0, 0, 1}, d[kCoeffs];
  for (int i = 0; i < kPoints; ++i) {
    p[0] = float(i % 1000), p[1] = float(i / 1000), p[2] = 0.5f;
    for (int k = 0; k < kCoeffs; ++k) d[k] = float(i + k);
    n[0] = float(i & 1);
    if (!w->WritePoint(p, n, 0.01f, d).ok()) std::abort();
  }
  if (!w->Finish().ok()) std::abort();
}

template <typename F>
void Timed(benchmark::State& state, const std::string& name, uint64_t bytes, F&& body) {
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    body();
    Record(name, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * kPoints);
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(bytes));
}

uint64_t FileBytes() { return PtcHeaderBytes(CoeffHeader(), 0) + uint64_t(kPoints) * PtcRecordBytes(kCoeffs); }

void BM_PlainCopy(benchmark::State& state) {
  const std::string src = Temp("src.ptc"), dst = Temp("copy.bin");
  if (!std::filesystem::exists(src)) WriteCloud(src, false);
  std::vector<char> buf(1 << 20);
  Timed(state, "plain copy", FileBytes(), [&] {
    FILE* in = std::fopen(src.c_str(), "rb");
    FILE* out = std::fopen(dst.c_str(), "wb");
    size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), in)) > 0) std::fwrite(buf.data(), 1, n, out);
    std::fclose(in);
    std::fclose(out);
  });
  std::filesystem::remove(dst);
}

void BM_PtcWrite(benchmark::State& state) {
  const std::string dst = Temp("write.ptc");
  Timed(state, "ptc write", FileBytes(), [&] { WriteCloud(dst, false); });
  std::filesystem::remove(dst);
}

void BM_PtcRead(benchmark::State& state) {
  const std::string src = Temp("src.ptc");
  if (!std::filesystem::exists(src)) WriteCloud(src, false);
  Timed(state, "ptc read (ReadPoint)", FileBytes(), [&] {
    auto r = PtcReader::Open(src);
    float p[3], n[3], rad, d[kCoeffs];
    double sum = 0;
    while (*r->ReadPoint(p, n, &rad, d)) sum += d[3] + n[0];
    benchmark::DoNotOptimize(sum);
  });
}

void BM_PtcLoad(benchmark::State& state) {
  const std::string src = Temp("src.ptc");
  if (!std::filesystem::exists(src)) WriteCloud(src, false);
  Timed(state, "ptc load (LoadPtc, SoA)", FileBytes(), [&] {
    auto c = LoadPtc(src);
    benchmark::DoNotOptimize(c->positions.data());
  });
}

void BM_PtcWriteGzip(benchmark::State& state) {
  const std::string dst = Temp("write.ptc.gz");
  Timed(state, "ptc write gzip -1", FileBytes(), [&] { WriteCloud(dst, true); });
  std::filesystem::copy_file(dst, Temp("src.ptc.gz"), std::filesystem::copy_options::overwrite_existing);
  std::filesystem::remove(dst);
}

void BM_PtcReadGzip(benchmark::State& state) {
  const std::string src = Temp("src.ptc.gz");
  if (!std::filesystem::exists(src)) WriteCloud(src, true);
  Timed(state, "ptc read gzip", FileBytes(), [&] {
    auto r = PtcReader::Open(src);
    float p[3], n[3], rad, d[kCoeffs];
    while (*r->ReadPoint(p, n, &rad, d)) benchmark::DoNotOptimize(d[0]);
  });
}

BENCHMARK(BM_PlainCopy)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PtcWrite)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PtcRead)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PtcLoad)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PtcWriteGzip)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PtcReadGzip)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  const double mb = double(FileBytes()) / 1e6;
  std::printf("\n%d points, %d coefficients, %.1f MB per file (best run of each)\n", kPoints, kCoeffs, mb);
  const auto copy = best.find("plain copy");
  for (const auto& [name, s] : best) {
    std::printf("  %-26s %8.1f MB/s %8.2f M points/s", name.c_str(), mb / s, kPoints / s / 1e6);
    if (copy != best.end()) std::printf("   %.2fx the plain copy's time", s / copy->second);
    std::printf("\n");
  }
  for (const char* f : {"src.ptc", "src.ptc.gz"}) std::filesystem::remove(Temp(f));
  return 0;
}
