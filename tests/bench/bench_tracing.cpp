// Rays per second of occlusion(), gather() and trace() inside shrender next
// to raw Embree on the same triangles and the same ray generator, in the
// same run (issue 13: "the cost per ray stays close to raw Embree").
//
// Scene: a 2 x 2 ground square at world z = 0 under a box of five polygons
// (z 0.2 to 0.6, x, y -0.4 to 0.4, open at the bottom), all polygons, so the
// renderer's ray scene is exactly their 12 triangles (two per polygon) and
// the raw scene below has the same ones. The frame is 64 x 64 pixels,
// orthographic, ShadingRate 1, PixelSamples 1, one thread; each shading point
// of the ground shoots SHL_BENCH_SAMPLES (default 256) cosine-weighted rays
// over its hemisphere. A frame's ray time is its process CPU time minus that
// of the same frame with 0 samples (which shades the same points; the
// machine is shared, so CPU rather than wall time); rays/s is the frame's
// traced rays over that time. The raw rates are CPU time too.
//
// Raw Embree: the same number of rays from a 64 x 64 lattice of ground
// points, directions from the renderer's own ConeSampler (raysampling.h),
// traced in streams of kRaysPerStream: rtcOccluded1M (what occlusion() and
// a gather of only "ray:direction" use) and rtcIntersect1M (gather with
// other outputs, trace).
//
//   build/tests/bench/bench_tracing [--benchmark_filter=...]
//   SHL_BENCH_SAMPLES=256 build/tests/bench/bench_tracing
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <ctime>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "raytrace/mesh.h"
#include "raytrace/scene.h"
#include "renderer/reyes/raysampling.h"
#include "renderer/reyes/renderer.h"
#include "renderer/ri/parser.h"
#include "util/parallel.h"

namespace shl::reyes {
namespace {

int Samples() {
  const char* s = std::getenv("SHL_BENCH_SAMPLES");
  return s && std::atoi(s) > 0 ? std::atoi(s) : 256;
}

// The shaders and the image, in a folder removed at exit.
struct ScratchDir {
  std::string path;
  ~ScratchDir() {
    std::error_code ignored;
    if (!path.empty()) std::filesystem::remove_all(path, ignored);
  }
};

std::string Dir() {
  static ScratchDir scratch;
  static const std::string d = [] {
    const std::string p = std::filesystem::temp_directory_path().string() + "/bench-tracing-" + std::to_string(getpid()) + "/";
    std::filesystem::create_directories(p);
    std::ofstream(p + "benchoccl.sl") << "surface benchoccl(float n = 0) { Ci = occlusion(P, normal(0, 0, 1), n); Oi = 1; }\n";
    std::ofstream(p + "benchgather.sl")
        << "surface benchgather(float n = 0) { float l = 0, h = 0;\n"
           "  if (n > 0) gather(\"\", P, normal(0, 0, 1), PI / 2, n, \"ray:length\", l) { h += 1; }\n"
           "  Ci = h; Oi = 1; }\n";
    std::ofstream(p + "benchtrace.sl")
        << "surface benchtrace(float n = 0) { color c = 0;\n"
           "  if (n > 0) c = trace(P, vector(0, 0, 1), \"samples\", n, \"samplecone\", PI / 2);\n"
           "  Ci = c; Oi = 1; }\n";
    scratch.path = p;
    return p;
  }();
  return d;
}

// The five box polygons (world space) and the ground.
const char* kBox =
    "Polygon \"P\" [-0.4 -0.4 0.6  0.4 -0.4 0.6  0.4 0.4 0.6  -0.4 0.4 0.6]\n"
    "Polygon \"P\" [-0.4 -0.4 0.2  0.4 -0.4 0.2  0.4 -0.4 0.6  -0.4 -0.4 0.6]\n"
    "Polygon \"P\" [-0.4 0.4 0.2  0.4 0.4 0.2  0.4 0.4 0.6  -0.4 0.4 0.6]\n"
    "Polygon \"P\" [-0.4 -0.4 0.2  -0.4 0.4 0.2  -0.4 0.4 0.6  -0.4 -0.4 0.6]\n"
    "Polygon \"P\" [0.4 -0.4 0.2  0.4 0.4 0.2  0.4 0.4 0.6  0.4 -0.4 0.6]\n";

std::string Rib(const std::string& shader, int samples) {
  return "Format 64 64 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\nPixelSamples 1 1\nShadingRate 1\n"
         "Translate 0 0 1\nWorldBegin\nAttribute \"visibility\" \"int trace\" [1]\nAttributeBegin\nSurface \"" +
         shader + "\" \"n\" " + std::to_string(samples) +
         "\nPolygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]\nAttributeEnd\nAttributeBegin\nSurface \"constant\"\n" + kBox +
         "AttributeEnd\nWorldEnd\n";
}

struct Timed {
  double seconds = 0;
  int64_t rays = 0;
};

Timed RenderOnce(const std::string& shader, int samples) {
  RendererConfig config;
  config.ribDir = Dir();
  config.standardShaderPath = SHL_SOURCE_DIR "/shaders";
  config.displayOverride = Dir() + "out.tif";
  ThreadLimit limit(1);
  Renderer renderer(config);
  const std::clock_t start = std::clock();
  Status s = ri::ParseRibString(Rib(shader, samples), renderer);
  Timed t;
  t.seconds = double(std::clock() - start) / CLOCKS_PER_SEC;
  if (s.ok() && renderer.Result().ok() && !renderer.Frames().empty()) t.rays = renderer.Frames().back().stats.rays;
  return t;
}

void InsideShrender(benchmark::State& state, const char* shader) {
  const int samples = Samples();
  int64_t rays = 0;
  double seconds = 0;
  RenderOnce(shader, 1);  // compiles the shaders
  for (auto _ : state) {
    const Timed base = RenderOnce(shader, 0), traced = RenderOnce(shader, samples);
    rays += traced.rays;
    seconds += std::max(1e-9, traced.seconds - base.seconds);
  }
  state.counters["rays"] = double(rays) / double(state.iterations());
  state.counters["rays/s"] = double(rays) / seconds;
}

void BM_OcclusionInShrender(benchmark::State& state) { InsideShrender(state, "benchoccl"); }
void BM_GatherInShrender(benchmark::State& state) { InsideShrender(state, "benchgather"); }
void BM_TraceInShrender(benchmark::State& state) { InsideShrender(state, "benchtrace"); }

// The renderer's camera space is world translated by +1 in z.
Scene RawScene() {
  TriangleMesh m;
  auto quad = [&](Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
    const uint32_t base = uint32_t(m.positions.size());
    for (Vec3 v : {a, b, c, d}) m.positions.push_back(v + Vec3(0, 0, 1));
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  };
  quad({-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0});
  const float r = 0.4f, lo = 0.2f, hi = 0.6f;
  quad({-r, -r, hi}, {r, -r, hi}, {r, r, hi}, {-r, r, hi});
  quad({-r, -r, lo}, {r, -r, lo}, {r, -r, hi}, {-r, -r, hi});
  quad({-r, r, lo}, {r, r, lo}, {r, r, hi}, {-r, r, hi});
  quad({-r, -r, lo}, {-r, r, lo}, {-r, r, hi}, {-r, -r, hi});
  quad({r, -r, lo}, {r, r, lo}, {r, r, hi}, {r, -r, hi});
  Scene s;
  (void)s.AddMesh(m, "bench");
  (void)s.Commit();
  return s;
}

// The rays of the lattice's points, one stream of at most kRaysPerStream at
// a time, handed to trace().
template <class F>
int64_t ForLatticeRays(int samples, F&& trace) {
  std::vector<Ray> batch;
  int64_t rays = 0;
  const ConeSampler::Cone cone(float(std::numbers::pi / 2));
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i) {
      const Vec3 p(-1 + (i + 0.5f) / 32, -1 + (j + 0.5f) / 32, 1);
      const ConeSampler sample(Vec3(0, 0, 1), cone, true, PointSeed(nullptr, j * 64 + i, 0x0cc1));
      for (int k = 0; k < samples; ++k) {
        batch.emplace_back(p, sample(k, samples), 1e-3f, std::numeric_limits<float>::infinity());
        if (batch.size() >= size_t(kRaysPerStream)) rays += trace(batch), batch.clear();
      }
    }
  if (!batch.empty()) rays += trace(batch);
  return rays;
}

void BM_RawEmbreeOccluded(benchmark::State& state) {
  const Scene scene = RawScene();
  int64_t rays = 0;
  for (auto _ : state)
    rays += ForLatticeRays(Samples(), [&](std::vector<Ray>& b) {
      scene.Occluded(std::span<Ray>(b));
      return int64_t(b.size());
    });
  state.counters["rays/s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);  // per CPU second
}

void BM_RawEmbreeIntersect(benchmark::State& state) {
  const Scene scene = RawScene();
  std::vector<Hit> hits;
  int64_t rays = 0;
  for (auto _ : state)
    rays += ForLatticeRays(Samples(), [&](std::vector<Ray>& b) {
      hits.resize(b.size());
      scene.Intersect(b, hits);
      return int64_t(b.size());
    });
  state.counters["rays/s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);  // per CPU second
}

BENCHMARK(BM_OcclusionInShrender)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_GatherInShrender)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TraceInShrender)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RawEmbreeOccluded)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RawEmbreeIntersect)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace shl::reyes

BENCHMARK_MAIN();
