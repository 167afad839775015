// The grid VM against the same shading written directly in C++: a plastic
// shader (ambient + diffuse + specular from two lights) on 256-point grids.
// Compare ns/point of BM_PlasticVm with BM_PlasticCpp from the same run.
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "renderer/sl/builtins.h"
#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"

namespace {

using namespace shl;
using namespace shl::sl;

constexpr int kGrid = 256;

const char* kPlastic = R"(
surface plastic(float Ks = .5, Kd = .5, Ka = 1, roughness = .1; color specularcolor = 1) {
  normal Nf = faceforward(normalize(N), I);
  vector V = -normalize(I);
  Oi = Os;
  Ci = Os * (Cs * (Ka * ambient() + Kd * diffuse(Nf)) + specularcolor * Ks * specular(Nf, V, roughness));
}
)";

struct Scene {
  std::vector<float> P, N, I, Cs, Os;
  std::vector<LightSample> lights;
  Scene() {
    for (int i = 0; i < kGrid; ++i) {
      float u = float(i % 16) / 15, v = float(i / 16) / 15;
      Vec3 n = glm::normalize(Vec3(u - 0.5f, v - 0.5f, 1));
      for (int k = 0; k < 3; ++k) {
        P.push_back(k == 0 ? u : k == 1 ? v : 5);
        N.push_back(n[k]);
        I.push_back(k == 0 ? u : k == 1 ? v : 5);
        Cs.push_back(0.8f);
        Os.push_back(1);
      }
    }
    for (int l = 0; l < 2; ++l) {
      LightSample s;
      Vec3 dir = glm::normalize(l == 0 ? Vec3(0.3f, 0.4f, -1) : Vec3(-0.5f, 0.1f, -1));
      for (int i = 0; i < kGrid; ++i)
        for (int k = 0; k < 3; ++k) s.L.push_back(dir[k]), s.Cl.push_back(l == 0 ? 1.f : 0.5f);
      lights.push_back(s);
    }
    LightSample amb;
    amb.Cl.assign(size_t(kGrid) * 3, 0.05f);
    lights.push_back(amb);
  }
};

class Host : public ShadingHost {
 public:
  explicit Host(const Scene& s) : scene(s) {}
  Status Illuminance(const IlluminanceQuery&, std::vector<LightSample>& out) override {
    out = scene.lights;
    return {};
  }
  const Scene& scene;
};

void BM_PlasticVm(benchmark::State& state) {
  Scene scene;
  Host host(scene);
  auto prog = CompileShader("plastic.sl", kPlastic);
  if (!prog) {
    state.SkipWithError(prog.message().c_str());
    return;
  }
  Shader sh(std::make_shared<Program>(*prog));
  sh.SetGrid(kGrid);
  sh.SetHost(&host);
  (void)sh.SetGlobal("P", scene.P.data());
  (void)sh.SetGlobal("N", scene.N.data());
  (void)sh.SetGlobal("I", scene.I.data());
  (void)sh.SetGlobal("Cs", scene.Cs.data());
  (void)sh.SetGlobal("Os", scene.Os.data());
  for (auto _ : state) {
    Status s = sh.Run();
    if (!s.ok()) state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(sh.Value("Ci"));
  }
  state.SetItemsProcessed(state.iterations() * kGrid);
  state.counters["ns_per_point"] =
      benchmark::Counter(double(kGrid), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PlasticVm);

// The same shading in straight C++ (one pass over the points, the light
// list fetched from the host once per grid as the VM does).
void BM_PlasticCpp(benchmark::State& state) {
  Scene scene;
  Host host(scene);
  std::vector<float> Ci(size_t(kGrid) * 3), Oi(size_t(kGrid) * 3);
  const float Ks = .5f, Kd = .5f, Ka = 1, roughness = .1f;
  const Vec3 specularcolor(1);
  std::vector<LightSample> lights;
  for (auto _ : state) {
    IlluminanceQuery q;
    q.n = kGrid;
    q.P = scene.P.data();
    (void)host.Illuminance(q, lights);
    for (int i = 0; i < kGrid; ++i) {
      auto get = [&](const std::vector<float>& a) { return Vec3(a[size_t(i) * 3], a[size_t(i) * 3 + 1], a[size_t(i) * 3 + 2]); };
      Vec3 n = glm::normalize(get(scene.N)), I = get(scene.I);
      Vec3 Nf = glm::dot(-I, n) < 0 ? -n : n;
      Vec3 V = -glm::normalize(I);
      Vec3 amb(0), diff(0), spec(0);
      for (const LightSample& l : lights) {
        Vec3 cl = get(l.Cl);
        if (l.L.empty()) {
          amb += cl;
          continue;
        }
        Vec3 L = glm::normalize(get(l.L));
        float d = glm::dot(Nf, L);
        if (d <= 0) continue;
        diff += cl * d;
        Vec3 H = glm::normalize(L + V);
        spec += cl * std::pow(std::max(0.f, glm::dot(Nf, H)), 1 / roughness);
      }
      Vec3 os = get(scene.Os), cs = get(scene.Cs);
      Vec3 c = os * (cs * (Ka * amb + Kd * diff) + specularcolor * Ks * spec);
      for (int k = 0; k < 3; ++k) Ci[size_t(i) * 3 + k] = c[k], Oi[size_t(i) * 3 + k] = os[k];
    }
    benchmark::DoNotOptimize(Ci.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kGrid);
  state.counters["ns_per_point"] =
      benchmark::Counter(double(kGrid), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PlasticCpp);

}  // namespace

BENCHMARK_MAIN();
