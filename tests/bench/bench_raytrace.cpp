// shbake's speed against the raw Embree ray time for exactly the same rays,
// measured in the same run (DESIGN.md budget: at most 1.25x; issue 5 goal
// 1.1x), plus peak memory next to the size of the points and the BVH.
//
// Scene: the Stanford bunny (scripts/fetch-data) subdivided 4 times (~940k
// triangles) on a subdivided ground plane (~131k), so about 1.07M triangles;
// 1,098,090 area-uniform Morton-sorted points as in thesis table 6.1, 256
// full-sphere Hammersley rays per point, 16 coefficients, 2 threads. The
// points baked per iteration are a prefix of SHL_BENCH_POINTS (default
// 32768; set it to 1098090 for the whole cloud). Occluders: the mesh
// (BM_*Mesh) or the cloud's points as disks (BM_*Disks).
//
//   build/tests/bench/bench_raytrace [--benchmark_min_time=...]
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>

#include "raytrace/mesh.h"
#include "raytrace/scene.h"
#include "raytrace/surfacesample.h"
#include "tools/shpipeline/bake.h"
#include "util/parallel.h"

namespace shl {
namespace {

constexpr uint64_t kPoints = 1098090;

struct World {
  std::vector<Vec3> p, n;
  std::vector<float> r;
  Scene meshScene, diskScene;
  size_t bakePoints = 0;
  size_t triangles = 0;
};

World* TheWorld() {
  static World* w = [] {
    auto* w = new World;
    std::string path = std::getenv("SHL_BUNNY") ? std::getenv("SHL_BUNNY") : SHL_BINARY_DIR "/data/bunny.obj";
    TriangleMesh mesh;
    auto bunny = LoadMesh(path);
    if (bunny) {
      mesh = Subdivide(*bunny, 4);
    } else {
      std::fprintf(stderr, "bench_raytrace: %s (run scripts/fetch-data); using a tilted plane\n",
                   bunny.message().c_str());
      mesh = Subdivide(GroundPlane({0, 2, 0}, 5), 9);
      for (Vec3& v : mesh.positions) v.y += 0.3f * v.x;
    }
    mesh.Append(Subdivide(GroundPlane({0, 0, 0}, 20), 8));
    ComputeVertexNormals(mesh);
    w->triangles = mesh.TriangleCount();
    auto samples = SampleSurface(mesh, kPoints, 1);
    CHECK(samples.has_value());
    MortonSort(*samples);
    for (const SurfaceSample& s : *samples) w->p.push_back(s.position), w->n.push_back(s.normal), w->r.push_back(s.radius);
    const auto t0 = std::chrono::steady_clock::now();
    CHECK(w->meshScene.AddMesh(mesh).has_value());
    CHECK(w->meshScene.Commit().ok());
    const double build = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK(w->diskScene.AddDisks(w->p, w->n, w->r).has_value());
    CHECK(w->diskScene.Commit().ok());
    const char* env = std::getenv("SHL_BENCH_POINTS");
    w->bakePoints = std::min<size_t>(kPoints, env ? std::strtoull(env, nullptr, 10) : 32768);
    std::fprintf(stderr, "bench_raytrace: %zu triangles (BVH %.1f MiB, built in %.2f s), %zu points (disk BVH %.1f MiB), baking %zu per iteration\n",
                 w->triangles, double(w->meshScene.MemoryBytes()) / (1 << 20), build, w->p.size(),
                 double(w->diskScene.MemoryBytes()) / (1 << 20), w->bakePoints);
    return w;
  }();
  return w;
}

BakeOptions Options() {
  BakeOptions o;
  o.samples = 256;
  o.bands = 4;
  return o;
}

std::map<std::string, double> secondsPerPoint;

// Raw Embree: the bake's rays, generated untimed in blocks, cast in streams of
// 16 points' rays over 2 threads; only the casting is timed.
void RawRays(benchmark::State& state, bool disks) {
  World& w = *TheWorld();
  const Scene& scene = disks ? w.diskScene : w.meshScene;
  ThreadLimit limit(2);
  const BakeOptions o = Options();
  const std::vector<Vec3> local = BakeLocalSamples(o);
  const BakePoints pts{w.p, w.n, w.r, Mat4(1.0f)};
  const size_t block = 2048, ns = local.size();
  std::vector<Ray> pristine(block * ns), rays(block * ns);
  double total = 0;
  for (auto _ : state) {
    double elapsed = 0;
    for (size_t b0 = 0; b0 < w.bakePoints; b0 += block) {
      const size_t b1 = std::min(w.bakePoints, b0 + block);
      for (size_t p = b0; p < b1; ++p) BakeRays(pts, p, o, local, &pristine[(p - b0) * ns]);
      std::copy(pristine.begin(), pristine.begin() + (b1 - b0) * ns, rays.begin());
      const auto t0 = std::chrono::steady_clock::now();
      ParallelFor(0, int64_t((b1 - b0 + kBakeBatch - 1) / kBakeBatch), 1, [&](int64_t s, int64_t e) {
        for (int64_t k = s; k < e; ++k) {
          const size_t q0 = size_t(k) * kBakeBatch, q1 = std::min(b1 - b0, q0 + kBakeBatch);
          scene.Occluded(std::span<Ray>(&rays[q0 * ns], (q1 - q0) * ns));
        }
      });
      elapsed += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    state.SetIterationTime(elapsed);
    total += elapsed;
  }
  const double perPoint = total / double(state.iterations()) / double(w.bakePoints);
  secondsPerPoint[disks ? "raw_disks" : "raw_mesh"] = perPoint;
  state.counters["points/s"] = 1.0 / perPoint;
  state.counters["Mrays/s"] = double(ns) / perPoint * 1e-6;
}

void FullBake(benchmark::State& state, bool disks) {
  World& w = *TheWorld();
  const Scene& scene = disks ? w.diskScene : w.meshScene;
  ThreadLimit limit(2);
  const BakeOptions o = Options();
  const BakePoints pts{w.p, w.n, w.r, Mat4(1.0f)};
  std::vector<float> c(w.bakePoints * 16), occ(w.bakePoints);
  double total = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    CHECK(Bake(scene, pts, {0, w.bakePoints}, o, c, occ).ok());
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.SetIterationTime(elapsed);
    total += elapsed;
    benchmark::DoNotOptimize(c.data());
  }
  const double perPoint = total / double(state.iterations()) / double(w.bakePoints);
  secondsPerPoint[disks ? "bake_disks" : "bake_mesh"] = perPoint;
  state.counters["points/s"] = 1.0 / perPoint;
  state.counters["Mrays/s"] = 256.0 / perPoint * 1e-6;
}

BENCHMARK_CAPTURE(RawRays, Mesh, false)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(FullBake, Mesh, false)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(RawRays, Disks, true)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(FullBake, Disks, true)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
}  // namespace shl

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  auto& s = shl::secondsPerPoint;
  for (const char* kind : {"mesh", "disks"}) {
    const std::string raw = std::string("raw_") + kind, bake = std::string("bake_") + kind;
    if (s.count(raw) && s.count(bake))
      std::printf("bake / raw Embree time for the same rays (%s occluders): %.3fx  (bake %.0f points/s; "
                  "1,098,090 points would take %.1f s)\n",
                  kind, s[bake] / s[raw], 1.0 / s[bake], s[bake] * 1098090.0);
  }
  if (shl::TheWorld()) {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    const shl::World& w = *shl::TheWorld();
    const double points = double(w.p.size()) * (2 * sizeof(shl::Vec3) + sizeof(float));
    std::printf("peak RSS %.0f MiB; points %.0f MiB + mesh BVH %.0f MiB + disk BVH %.0f MiB "
                "(the process also holds the subdivided mesh and bake outputs)\n",
                double(ru.ru_maxrss) / 1024.0, points / (1 << 20), double(w.meshScene.MemoryBytes()) / (1 << 20),
                double(w.diskScene.MemoryBytes()) / (1 << 20));
  }
  benchmark::Shutdown();
  return 0;
}
