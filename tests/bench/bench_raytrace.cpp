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
// (BM_*Mesh) or the cloud's points as disks: the default quads with the
// exact-disk filter (BM_*Disks) or Embree's oriented disc points
// (BM_*DisksEmbree, what the bake used before). SHL_BENCH_RADIUS_SCALE
// scales the disk occluders' radii (default 1: the cloud's 1.5x-spacing
// radii, as meshtoptc writes them).
//
//   build/tests/bench/bench_raytrace [--benchmark_min_time=...]
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>

#include "raytrace/mesh.h"
#include "raytrace/scene.h"
#include "raytrace/surfacesample.h"
#include "pipeline/bake.h"
#include "pipeline/relight.h"
#include "util/parallel.h"

namespace shl {
namespace {

constexpr uint64_t kPoints = 1098090;

struct World {
  std::vector<Vec3> p, n;
  std::vector<float> r;
  Scene meshScene, diskScene, embreeDiskScene;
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
    // Independent placement: the cloud the figures in docs/bake.md were
    // measured on, and seconds less setup than blue noise at this size.
    auto samples = SampleSurface(mesh, kPoints, 1, 1.5f, SurfacePlacement::kIndependent);
    CHECK(samples.has_value());
    MortonSort(*samples);
    for (const SurfaceSample& s : *samples) w->p.push_back(s.position), w->n.push_back(s.normal), w->r.push_back(s.radius);
    const auto t0 = std::chrono::steady_clock::now();
    CHECK(w->meshScene.AddMesh(mesh).has_value());
    CHECK(w->meshScene.Commit().ok());
    const double build = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    DiskOptions disks;
    if (const char* scale = std::getenv("SHL_BENCH_RADIUS_SCALE")) disks.radiusScale = std::strtof(scale, nullptr);
    const auto t1 = std::chrono::steady_clock::now();
    CHECK(w->diskScene.AddDisks(w->p, w->n, w->r, "disks", disks).has_value());
    CHECK(w->diskScene.Commit().ok());
    const double quadBuild = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    disks.primitive = DiskPrimitive::EmbreeDisc;
    const auto t2 = std::chrono::steady_clock::now();
    CHECK(w->embreeDiskScene.AddDisks(w->p, w->n, w->r, "disks", disks).has_value());
    CHECK(w->embreeDiskScene.Commit().ok());
    const double discBuild = std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
    std::fprintf(stderr, "bench_raytrace: disk occluders (radius scale %g): quads %.1f MiB built in %.2f s, "
                 "Embree discs %.1f MiB built in %.2f s\n", double(disks.radiusScale),
                 double(w->diskScene.MemoryBytes()) / (1 << 20), quadBuild,
                 double(w->embreeDiskScene.MemoryBytes()) / (1 << 20), discBuild);
    const char* env = std::getenv("SHL_BENCH_POINTS");
    w->bakePoints = std::min<size_t>(kPoints, env ? std::strtoull(env, nullptr, 10) : 32768);
    std::fprintf(stderr, "bench_raytrace: %zu triangles (BVH %.1f MiB, built in %.2f s), %zu points (disk BVH %.1f MiB), baking %zu per iteration\n",
                 w->triangles, double(w->meshScene.MemoryBytes()) / (1 << 20), build, w->p.size(),
                 double(w->diskScene.MemoryBytes()) / (1 << 20), w->bakePoints);
    return w;
  }();
  return w;
}


struct Ratio {
  double rawWall = 0, bakeWall = 0, rawCpu = 0, bakeCpu = 0, genWall = 0, genCpu = 0;
  size_t points = 0;
};
std::map<std::string, Ratio> results;

double CpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}
double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// For each block of 2048 points: (1) raw Embree: the bake's own rays,
// generated untimed, cast in streams of 16 points' rays on 2 threads;
// (2) the whole bake of the same block. Alternating block by block keeps
// the comparison fair on a machine whose load changes (wall and process CPU
// time are both reported).
enum class Occluders { Mesh, Disks, DisksEmbree };

void BakeVersusRaw(benchmark::State& state, Occluders kind) {
  World& w = *TheWorld();
  const Scene& scene = kind == Occluders::Mesh ? w.meshScene
                       : kind == Occluders::Disks ? w.diskScene : w.embreeDiskScene;
  ThreadLimit limit(2);
  BakeOptions o;
  o.samples = 256;
  o.bands = 4;
  const std::vector<Vec3> local = BakeLocalSamples(o);
  const BakePoints pts{w.p, w.n, w.r, Mat4(1.0f)};
  const size_t block = 2048, ns = local.size();
  std::vector<Ray> rays(block * ns);
  std::vector<float> c(block * 16), occ(block);
  Ratio& r = results[kind == Occluders::Mesh ? "mesh" : kind == Occluders::Disks ? "disk (quad)" : "disk (Embree disc)"];
  for (auto _ : state) {
    double bakeWall = 0;
    for (size_t b0 = 0; b0 < w.bakePoints; b0 += block) {
      const size_t b1 = std::min(w.bakePoints, b0 + block);
      for (size_t p = b0; p < b1; ++p) BakeRays(pts, p, o, local, &rays[(p - b0) * ns]);
      double t0 = WallSeconds(), c0 = CpuSeconds();
      ParallelFor(0, int64_t((b1 - b0 + kBakeBatch - 1) / kBakeBatch), 1, [&](int64_t s, int64_t e) {
        for (int64_t k = s; k < e; ++k) {
          const size_t q0 = size_t(k) * kBakeBatch, q1 = std::min(b1 - b0, q0 + kBakeBatch);
          scene.Occluded(std::span<Ray>(&rays[q0 * ns], (q1 - q0) * ns));
        }
      });
      r.rawWall += WallSeconds() - t0, r.rawCpu += CpuSeconds() - c0;
      if (std::getenv("SHL_BENCH_GENCAST")) {
        // Diagnostic: generation + cast per 16-point batch, no projection.
        t0 = WallSeconds(), c0 = CpuSeconds();
        ParallelFor(int64_t(b0 / kBakeBatch), int64_t((b1 + kBakeBatch - 1) / kBakeBatch), 1, [&](int64_t s, int64_t e) {
          thread_local std::vector<Ray> batch;
          batch.resize(kBakeBatch * ns);
          for (int64_t k = s; k < e; ++k) {
            const size_t q0 = size_t(k) * kBakeBatch, q1 = std::min(b1, q0 + kBakeBatch);
            for (size_t q = q0; q < q1; ++q) BakeRays(pts, q, o, local, &batch[(q - q0) * ns]);
            scene.Occluded(std::span<Ray>(batch.data(), (q1 - q0) * ns));
          }
        });
        r.genWall += WallSeconds() - t0, r.genCpu += CpuSeconds() - c0;
      }
      t0 = WallSeconds(), c0 = CpuSeconds();
      CHECK(Bake(scene, pts, {b0, b1}, o, std::span<float>(c.data(), (b1 - b0) * 16),
                 std::span<float>(occ.data(), b1 - b0))
                .ok());
      const double dt = WallSeconds() - t0;
      r.bakeWall += dt, r.bakeCpu += CpuSeconds() - c0, bakeWall += dt;
      benchmark::DoNotOptimize(c.data());
    }
    state.SetIterationTime(bakeWall);
    r.points += w.bakePoints;
  }
  state.counters["bake points/s"] = double(r.points) / r.bakeWall;
  state.counters["raw Mrays/s"] = double(r.points) * double(ns) / r.rawWall * 1e-6;
  state.counters["ratio wall"] = r.bakeWall / r.rawWall;
  state.counters["ratio cpu"] = r.bakeCpu / r.rawCpu;
  if (r.genWall > 0) state.counters["gen+cast/raw wall"] = r.genWall / r.rawWall;
}

// shrelight's arithmetic on 1M points (16 coefficients, a distant light and
// an environment): the dot products only, without file I/O.
void Relight1M(benchmark::State& state) {
  ThreadLimit limit(2);
  const size_t n = 1000000;
  std::vector<float> c(n * 16);
  for (size_t i = 0; i < c.size(); ++i) c[i] = float((i * 2654435761u) % 1000) * 1e-3f;
  RelightBasis basis;
  basis.bands = 4;
  basis.hasDirectional = basis.hasEnvironment = true;
  basis.directional.assign(16, 0.1f);
  basis.environment.assign(16, Vec3(0.1f, 0.2f, 0.3f));
  std::vector<float> un(n);
  std::vector<Vec3> irr(n);
  for (auto _ : state) {
    if (!Relight(basis, c.data(), n, un.data(), irr.data()).ok()) state.SkipWithError("relight failed");
    benchmark::DoNotOptimize(un.data());
    benchmark::DoNotOptimize(irr.data());
  }
  state.counters["points/s"] = benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(Relight1M)->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(BakeVersusRaw, Mesh, Occluders::Mesh)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BakeVersusRaw, Disks, Occluders::Disks)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BakeVersusRaw, DisksEmbree, Occluders::DisksEmbree)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace shl

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  for (const auto& [kind, r] : shl::results) {
    if (r.points == 0) continue;
    std::printf("%s occluders: bake %.0f points/s (%.2f M rays/s), raw Embree %.2f M rays/s for the same rays; "
                "bake / raw = %.3fx wall, %.3fx cpu; 1,098,090 points would take %.1f s\n",
                kind.c_str(), double(r.points) / r.bakeWall, double(r.points) * 256 / r.bakeWall * 1e-6,
                double(r.points) * 256 / r.rawWall * 1e-6, r.bakeWall / r.rawWall, r.bakeCpu / r.rawCpu,
                r.bakeWall / double(r.points) * 1098090.0);
  }
  if (!shl::results.empty()) {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    const shl::World& w = *shl::TheWorld();
    const double points = double(w.p.size()) * (2 * sizeof(shl::Vec3) + sizeof(float));
    std::printf("peak RSS %.0f MiB; points %.0f MiB + mesh BVH %.0f MiB + disk BVH %.0f MiB (Embree discs %.0f MiB) "
                "(the process also holds the subdivided mesh, its samples and per-block buffers)\n",
                double(ru.ru_maxrss) / 1024.0, points / (1 << 20), double(w.meshScene.MemoryBytes()) / (1 << 20),
                double(w.diskScene.MemoryBytes()) / (1 << 20), double(w.embreeDiskScene.MemoryBytes()) / (1 << 20));
  }
  benchmark::Shutdown();
  return 0;
}
