// texture() in the grid VM against the same lookups made directly through
// util/texture.h, on 16x16 grids over a 512x512 MIP-mapped texture with
// grid-derived footprints. Compare ns/point (items/s) of BM_TextureVm with
// BM_TextureDirect from the same run: the difference is the VM's share.
#include <filesystem>
#include <vector>

#include <benchmark/benchmark.h>

#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"
#include "util/texture.h"

namespace {

using namespace shl;
using namespace shl::sl;

constexpr int kSide = 16, kPoints = kSide * kSide;
constexpr float kStep = 1.f / 1024;

const std::string& TexturePath() {
  static const std::string path = [] {
    std::string p = (std::filesystem::temp_directory_path() / "shl_bench_sltex.tx").string();
    Image img(512, 512, 3);
    for (int y = 0; y < 512; ++y)
      for (int x = 0; x < 512; ++x) {
        float* c = img.At(x, y);
        c[0] = x / 512.f, c[1] = y / 512.f, c[2] = float((x / 32 + y / 32) % 2);
      }
    if (!MakeTexture(img, p).ok()) std::abort();
    return p;
  }();
  return path;
}

// The grid's corner moves over the texture from one grid to the next.
void GridCorner(int g, float& s0, float& t0) {
  s0 = float(g % 61) / 64.f;
  t0 = float(g % 53) / 64.f;
}

void BM_TextureVm(benchmark::State& state) {
  auto prog = CompileShader("b.sl",
                            "surface b(string name = \"\"; output varying color c = 0) { c = color texture(name, s, t); }");
  if (!prog) std::abort();
  Shader sh(std::make_shared<Program>(*prog));
  sh.SetGrid(kPoints, kSide, kSide);
  if (!sh.SetParameter("name", TexturePath()).ok()) std::abort();
  std::vector<float> s(kPoints), t(kPoints);
  int g = 0;
  for (auto _ : state) {
    float s0, t0;
    GridCorner(g++, s0, t0);
    for (int j = 0; j < kSide; ++j)
      for (int i = 0; i < kSide; ++i) s[j * kSide + i] = s0 + i * kStep, t[j * kSide + i] = t0 + j * kStep;
    (void)sh.SetGlobal("s", s.data());
    (void)sh.SetGlobal("t", t.data());
    if (!sh.Run().ok()) std::abort();
    benchmark::DoNotOptimize(sh.Value("c"));
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_TextureVm);

void BM_TextureDirect(benchmark::State& state) {
  auto tex = TextureFile::Open(TexturePath());
  if (!tex) std::abort();
  TextureLookupOptions opt;
  std::vector<float> out(size_t(kPoints) * 3);
  int g = 0;
  for (auto _ : state) {
    float s0, t0;
    GridCorner(g++, s0, t0);
    for (int j = 0; j < kSide; ++j)
      for (int i = 0; i < kSide; ++i)
        tex->Lookup(opt, s0 + i * kStep, t0 + j * kStep, kStep, 0, 0, kStep, 3, &out[size_t(j * kSide + i) * 3]);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_TextureDirect);

}  // namespace

BENCHMARK_MAIN();
