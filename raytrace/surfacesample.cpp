#include "raytrace/surfacesample.h"

#include <algorithm>
#include <limits>
#include <numeric>

#include "raytrace/sampleelimination.h"
#include "util/morton.h"
#include "util/parallel.h"
#include "util/random.h"

namespace shl {

namespace {

double TriangleArea(const TriangleMesh& m, size_t t) {
  const DVec3 a(m.positions[m.indices[3 * t]]), b(m.positions[m.indices[3 * t + 1]]),
      c(m.positions[m.indices[3 * t + 2]]);
  return 0.5 * glm::length(glm::cross(b - a, c - a));
}

}  // namespace

double SurfaceArea(const TriangleMesh& mesh) {
  double a = 0;
  for (size_t t = 0; t < mesh.TriangleCount(); ++t) a += TriangleArea(mesh, t);
  return a;
}

namespace {

// `count` points placed independently, uniform over the area (the
// candidates of the blue-noise placement).
std::vector<SurfaceSample> AreaUniformSamples(const TriangleMesh& mesh, uint64_t count, uint64_t seed, float radius) {
  const size_t nt = mesh.TriangleCount();
  std::vector<double> area(nt);
  for (size_t t = 0; t < nt; ++t) area[t] = TriangleArea(mesh, t);
  const double total = std::accumulate(area.begin(), area.end(), 0.0);
  // Samples per triangle: floor of the running expected count, so the total
  // is exactly `count` and every triangle gets its share within one sample.
  std::vector<uint64_t> first(nt + 1, 0);
  double running = 0;
  for (size_t t = 0; t < nt; ++t) {
    running += area[t] / total * double(count);
    first[t + 1] = std::min<uint64_t>(count, uint64_t(running + 0.5));
  }
  first[nt] = count;
  const bool normals = mesh.normals.size() == mesh.positions.size();
  std::vector<SurfaceSample> out(count);
  ParallelFor(0, int64_t(nt), 1024, [&](int64_t tb, int64_t te) {
    for (int64_t t = tb; t < te; ++t) {
      if (first[t + 1] == first[t]) continue;
      const uint32_t ia = mesh.indices[3 * t], ib = mesh.indices[3 * t + 1], ic = mesh.indices[3 * t + 2];
      const Vec3 a = mesh.positions[ia], b = mesh.positions[ib], c = mesh.positions[ic];
      Vec3 fn = glm::cross(b - a, c - a);
      const float fl = glm::length(fn);
      fn = fl > 0 ? fn / fl : Vec3(0, 0, 1);
      SplitMix64 rng{seed * 0x9E3779B97F4A7C15ull ^ (uint64_t(t) * 0xD1B54A32D192ED03ull + 1)};
      for (uint64_t k = first[t]; k < first[t + 1]; ++k) {
        // Uniform barycentrics: fold the unit square onto the triangle.
        float u = rng.UniformFloat(), v = rng.UniformFloat();
        if (u + v > 1) u = 1 - u, v = 1 - v;
        const float w = 1 - u - v;
        SurfaceSample& s = out[k];
        s.position = w * a + u * b + v * c;
        Vec3 n = fn;
        if (normals) {
          const Vec3 in = w * mesh.normals[ia] + u * mesh.normals[ib] + v * mesh.normals[ic];
          const float len = glm::length(in);
          if (len > 1e-6f && std::isfinite(len)) n = in / len;
        }
        s.normal = n;
        s.radius = radius;
        s.triangle = uint32_t(t);
      }
    }
  });
  return out;
}

}  // namespace

uint64_t SampleSurfaceBytes(uint64_t count, SurfacePlacement placement) {
  // Blue noise holds its candidates; the Morton sort afterwards holds the
  // samples, their keys and the sorted copy (32 + 16 + 32 bytes a point).
  const uint64_t sortBytes = 2 * sizeof(SurfaceSample) + 16;
  const uint64_t placeBytes =
      placement == SurfacePlacement::kBlueNoise ? kCandidatesPerPoint * kEliminationBytesPerCandidate : sortBytes;
  return count * std::max(placeBytes, sortBytes);
}

Expected<std::vector<SurfaceSample>> SampleSurface(const TriangleMesh& mesh, uint64_t count, uint64_t seed,
                                                   float overlap, SurfacePlacement placement) {
  if (Status s = mesh.Validate("mesh"); !s) return s;
  if (count == 0) return MakeError("no samples requested");
  const double total = SurfaceArea(mesh);
  if (!(total > 0) || !std::isfinite(total)) return MakeError("mesh has no surface area");
  const bool blueNoise = placement == SurfacePlacement::kBlueNoise;
  const uint64_t candidates = blueNoise ? count * kCandidatesPerPoint : count;
  if (blueNoise && candidates >= std::numeric_limits<uint32_t>::max())
    return MakeError(std::to_string(count) + " points are more than blue-noise placement handles (" +
                     std::to_string(std::numeric_limits<uint32_t>::max() / kCandidatesPerPoint) + ")");
  const float radius = float(std::sqrt(total / (kPi * double(count)))) * overlap;
  std::vector<SurfaceSample> samples = AreaUniformSamples(mesh, candidates, seed, radius);
  if (blueNoise)
    if (Status s = EliminateSamples(samples, count, total); !s) return s;
  return samples;
}

uint64_t MortonCode(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  uint64_t code = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const float extent = hi[axis] - lo[axis];
    const float f = extent > 0 ? (p[axis] - lo[axis]) / extent : 0.0f;
    const uint64_t q = uint64_t(std::clamp(f, 0.0f, 1.0f) * 2097151.0f);
    code |= morton::Spread(uint32_t(q)) << axis;
  }
  return code;
}

void MortonSort(std::vector<SurfaceSample>& samples) {
  if (samples.empty()) return;
  Vec3 lo = samples[0].position, hi = lo;
  for (const SurfaceSample& s : samples) lo = glm::min(lo, s.position), hi = glm::max(hi, s.position);
  std::vector<std::pair<uint64_t, uint32_t>> keys(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) keys[i] = {MortonCode(samples[i].position, lo, hi), uint32_t(i)};
  std::sort(keys.begin(), keys.end());
  std::vector<SurfaceSample> sorted(samples.size());
  for (size_t i = 0; i < keys.size(); ++i) sorted[i] = samples[keys[i].second];
  samples = std::move(sorted);
}

}  // namespace shl
