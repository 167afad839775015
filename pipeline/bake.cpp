#include "pipeline/bake.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <random>

#include "shadeops/sh/basis.h"
#include "raytrace/surfacesample.h"
#include "shadeops/sh/rotation.h"
#include "util/parallel.h"

namespace shl {

Expected<Transfer> ParseTransfer(const std::string& name) {
  if (name == "visibility") return Transfer::Visibility;
  if (name == "diffuse") return Transfer::Diffuse;
  return MakeError("--transfer: '" + name + "' is not one of visibility, diffuse");
}

Expected<BakeFrame> ParseBakeFrame(const std::string& name) {
  if (name == "eye" || name == "camera") return BakeFrame::Eye;
  if (name == "world") return BakeFrame::World;
  return MakeError("--frame: '" + name + "' is not one of eye, world");
}

Status BakeOptions::Validate() const {
  if (bands < 1 || bands > kBakeMaxBands)
    return MakeError("--bands " + std::to_string(bands) + " is outside 1.." + std::to_string(kBakeMaxBands) +
                     " (channel names coeff_NN hold at most 100 coefficients)");
  if (samples < 1 || samples > kBakeMaxSamples)
    return MakeError("--samples " + std::to_string(samples) + " is outside 1.." + std::to_string(kBakeMaxSamples));
  if (!std::isfinite(bias)) return MakeError("--bias must be a finite number");
  if (!(maxDistance > 0)) return MakeError("--maxdist must be positive");
  return {};
}

Status CheckBakeInput(const BakePoints& points, const std::string& name) {
  const size_t n = points.positions.size();
  if (points.normals.size() != n || points.radii.size() != n)
    return MakeError(name + ": positions, normals and radii differ in count");
  for (size_t i = 0; i < n; ++i) {
    const std::string where = name + ": point " + std::to_string(i);
    if (!IsFinite(points.positions[i])) return MakeError(where + ": position is not finite");
    if (!IsFinite(points.normals[i])) return MakeError(where + ": normal is not finite");
    if (glm::dot(points.normals[i], points.normals[i]) < 1e-12f)
      return MakeError(where + ": zero normal (the bake needs oriented points; was the cloud written without normals?)");
    if (!std::isfinite(points.radii[i]) || points.radii[i] < 0)
      return MakeError(where + ": radius is negative or not finite");
  }
  if (!IsFinite(points.worldToEye[0]) || !IsFinite(points.worldToEye[1]) || !IsFinite(points.worldToEye[2]) ||
      !IsFinite(points.worldToEye[3]))
    return MakeError(name + ": world2eye is not finite");
  if (std::abs(glm::determinant(Mat3(points.worldToEye))) < 1e-12f)
    return MakeError(name + ": world2eye is singular");
  return {};
}

Status ParseShard(const std::string& text, int& shard, int& shards) {
  const size_t slash = text.find('/');
  if (slash != std::string::npos) {
    auto a = std::from_chars(text.data(), text.data() + slash, shard);
    auto b = std::from_chars(text.data() + slash + 1, text.data() + text.size(), shards);
    if (a.ec == std::errc() && a.ptr == text.data() + slash && b.ec == std::errc() &&
        b.ptr == text.data() + text.size()) {
      if (shards < 1) return MakeError("--shard " + text + ": the shard count must be at least 1");
      if (shard < 0 || shard >= shards)
        return MakeError("--shard " + text + ": shard index must be in 0.." + std::to_string(shards - 1));
      return {};
    }
  }
  return MakeError("--shard: expected i/N (e.g. 0/4), got '" + text + "'");
}

Expected<PointRange> ShardRange(size_t count, int shard, int shards) {
  if (shards < 1 || shard < 0 || shard >= shards) return MakeError("shard out of range");
  const size_t batches = (count + kBakeBatch - 1) / kBakeBatch;
  const size_t b0 = batches * size_t(shard) / size_t(shards);
  const size_t b1 = batches * size_t(shard + 1) / size_t(shards);
  return PointRange{std::min(count, b0 * kBakeBatch), std::min(count, b1 * kBakeBatch)};
}

namespace {

uint64_t Mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// The per-point frame: z = normal, turned about it by a hashed angle.
void PointFrame(const Vec3& normal, uint64_t seed, size_t index, Vec3& t, Vec3& b, Vec3& n) {
  n = glm::normalize(normal);
  Vec3 t0, b0;
  OrthonormalTangents(n, t0, b0);
  const uint64_t h = Mix(seed * 0x9E3779B97F4A7C15ull + Mix(uint64_t(index) + 0x632BE59BD9B4E019ull));
  const float angle = float(double(h >> 11) * (2.0 * kPi / 9007199254740992.0));
  const float c = std::cos(angle), s = std::sin(angle);
  t = c * t0 + s * b0;
  b = -s * t0 + c * b0;
}

struct BakeScratch {
  std::vector<Ray> rays;
  std::vector<float> f, cl, generic;
  std::vector<double> acc;
};

// sum_k a[k] b[k] with 16 independent partial sums: no latency chain, and
// the compiler vectorises it; the fixed order keeps results deterministic.
float Dot(const float* a, const float* b, size_t n) {
  float acc[16] = {0};
  size_t k = 0;
  for (; k + 16 <= n; k += 16)
    for (int j = 0; j < 16; ++j) acc[j] += a[k + j] * b[k + j];
  for (; k < n; ++k) acc[k % 16] += a[k] * b[k];
  float s = 0;
  for (int j = 0; j < 16; ++j) s += acc[j];
  return s;
}

float PointBias(const BakeOptions& o, float radius) { return o.bias >= 0 ? o.bias : radius; }

void RowsCols(int n, int& rows, int& cols) {
  rows = 1;
  for (int r = int(std::sqrt(double(n))); r >= 1; --r)
    if (n % r == 0) {
      rows = r;
      break;
    }
  cols = n / rows;
}

// The points of range in Morton (Z-order) order of their positions: points
// from other tools come in any order, and rays of neighbouring points
// traverse the same BVH nodes, so baking in this order keeps them in cache
// (issue 13: 15.5-17.4 M rays/s in random order, 19.6 sorted). Ties keep
// input order, so the order is a function of the range's points only.
std::vector<uint32_t> MortonOrder(std::span<const Vec3> positions, PointRange range) {
  std::vector<uint32_t> order(range.end - range.begin);
  if (order.empty()) return order;
  Vec3 lo = positions[range.begin], hi = lo;
  for (size_t p = range.begin; p < range.end; ++p) lo = glm::min(lo, positions[p]), hi = glm::max(hi, positions[p]);
  std::vector<std::pair<uint64_t, uint32_t>> keys(order.size());
  ParallelFor(0, int64_t(order.size()), 4096, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i)
      keys[size_t(i)] = {MortonCode(positions[range.begin + size_t(i)], lo, hi), uint32_t(range.begin + size_t(i))};
  });
  std::sort(keys.begin(), keys.end());
  for (size_t i = 0; i < keys.size(); ++i) order[i] = keys[i].second;
  return order;
}

}  // namespace

std::vector<Vec3> BakeLocalSamples(const BakeOptions& options) {
  SampleOptions so;
  so.distribution = options.distribution;
  so.domain = options.hemisphere ? SampleDomain::Hemisphere : SampleDomain::Sphere;
  so.seed = options.seed;
  int rows, cols;
  RowsCols(options.samples, rows, cols);
  std::vector<Vec3> out;
  GenerateSamplesInto(rows, cols, so, out);
  return out;
}

void BakeRays(const BakePoints& points, size_t index, const BakeOptions& options,
              const std::vector<Vec3>& local, Ray* rays) {
  Vec3 t, b, n;
  PointFrame(points.normals[index], options.seed, index, t, b, n);
  const Vec3 o = points.positions[index];
  const float tnear = PointBias(options, points.radii[index]);
  for (size_t k = 0; k < local.size(); ++k) {
    const Vec3& l = local[k];
    rays[k].Set(o, l.x * t + l.y * b + l.z * n, tnear, options.maxDistance);
  }
}

namespace {

// The bake into outputs of any stride (the public overloads check sizes).
Status BakeStrided(const Scene& scene, const BakePoints& points, PointRange range, const BakeOptions& options,
                   float* coefficients, size_t coefficientStride, float* occlusion, size_t occlusionStride,
                   ProgressBar* progress) {
  if (Status s = options.Validate(); !s) return s;
  if (range.end > points.positions.size() || range.begin > range.end) return MakeError("bake: bad point range");
  const int nc = options.Coefficients();
  const std::vector<Vec3> local = BakeLocalSamples(options);
  const size_t ns = local.size();
  const double weight = SampleWeight(options.hemisphere ? SampleDomain::Hemisphere : SampleDomain::Sphere, ns);
  const Mat3 toFrame = options.frame == BakeFrame::Eye ? Mat3(points.worldToEye) : Mat3(1.0f);
  const Mat3 gram = glm::transpose(toFrame) * toFrame;
  bool orthonormal = true;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) orthonormal &= std::abs(gram[a][b] - (a == b ? 1.0f : 0.0f)) < 1e-5f;
  const bool reflection = glm::determinant(toFrame) < 0;

  // Fast path (orthonormal frames, the usual case): project in the point's
  // local frame against a table of Y_i(local samples) computed once, then
  // rotate the coefficients into the output frame (ShRotation; a reflection,
  // such as RenderMan's left-handed camera, is the rotation -R after the
  // parity (-1)^l). Much cheaper than evaluating the basis per ray.
  std::vector<float> table(static_cast<size_t>(nc) * ns);
  {
    std::vector<double> y(static_cast<size_t>(nc));
    for (size_t k = 0; k < ns; ++k) {
      ShEvalGeneric(options.bands, DVec3(local[k]), y.data());
      for (int i = 0; i < nc; ++i) table[size_t(i) * ns + k] = float(y[i]);
    }
  }

  // Batches of kBakeBatch points taken along a Morton curve. A point's rays
  // and their projection depend only on its index (the frame's angle is
  // hashed from it) and an occlusion ray's answer only on the ray, so the
  // results do not depend on the order, the shard or the thread split.
  const std::vector<uint32_t> order = MortonOrder(points.positions, range);
  const size_t batches = (order.size() + kBakeBatch - 1) / kBakeBatch;
  ParallelFor(0, int64_t(batches), 1, [&](int64_t bb, int64_t be) {
    // Per-thread scratch kept across tasks and calls: a fresh 200 KB ray
    // buffer per task costs an mmap plus page faults (measured 10-30% of the
    // bake on these VMs).
    thread_local BakeScratch scratch;
    scratch.rays.resize(kBakeBatch * ns);
    scratch.f.resize(ns);
    scratch.cl.resize(static_cast<size_t>(nc));
    scratch.generic.resize(static_cast<size_t>(nc));
    scratch.acc.resize(static_cast<size_t>(nc));
    std::vector<Ray>& rays = scratch.rays;
    std::vector<float>& f = scratch.f;
    std::vector<float>& cl = scratch.cl;
    std::vector<float>& generic = scratch.generic;
    std::vector<double>& acc = scratch.acc;
    for (int64_t batch = bb; batch < be; ++batch) {
      const size_t j0 = size_t(batch) * kBakeBatch;
      const size_t j1 = std::min(order.size(), j0 + kBakeBatch);
      for (size_t j = j0; j < j1; ++j) BakeRays(points, order[j], options, local, &rays[(j - j0) * ns]);
      scene.Occluded(std::span<Ray>(rays.data(), (j1 - j0) * ns));
      for (size_t j = j0; j < j1; ++j) {
        const size_t p = order[j];
        const Ray* r = &rays[(j - j0) * ns];
        size_t blocked = 0;
        for (size_t k = 0; k < ns; ++k) {
          const bool visible = !r[k].Blocked();
          blocked += !visible;
          // In the point frame the cosine with the normal is local z.
          const float v = visible ? 1.0f : 0.0f;
          f[k] = options.transfer == Transfer::Diffuse ? v * std::max(local[k].z, 0.0f) : v;
        }
        occlusion[(p - range.begin) * occlusionStride] = float(double(blocked) / double(ns));
        float* out = &coefficients[(p - range.begin) * coefficientStride];
        if (orthonormal) {
          for (int i = 0; i < nc; ++i) cl[i] = float(double(Dot(f.data(), &table[size_t(i) * ns], ns)) * weight);
          Vec3 t, b, n;
          PointFrame(points.normals[p], options.seed, p, t, b, n);
          // local -> output frame; columns are the images of the local axes.
          Mat3 m = toFrame * Mat3(t, b, n);
          if (reflection) {
            m = -m;
            for (int l = 1; l < options.bands; l += 2)
              for (int i = l * l; i < (l + 1) * (l + 1); ++i) cl[i] = -cl[i];
          }
          ShRotateDirect(options.bands, DMat3(m), cl.data(), out);
        } else {
          // General linear frames: evaluate the basis at each direction.
          std::fill(acc.begin(), acc.end(), 0.0);
          for (size_t k = 0; k < ns; ++k) {
            if (f[k] == 0) continue;
            ShEvalGeneric(options.bands, glm::normalize(toFrame * r[k].Direction()), generic.data());
            for (int i = 0; i < nc; ++i) acc[i] += double(f[k]) * generic[i];
          }
          for (int i = 0; i < nc; ++i) out[i] = float(acc[i] * weight);
        }
      }
      if (progress) progress->Update(j1 - j0);
    }
  });
  return {};
}

}  // namespace

Status Bake(const Scene& scene, const BakePoints& points, PointRange range, const BakeOptions& options,
            std::span<float> coefficients, std::span<float> occlusion, ProgressBar* progress) {
  if (range.end < range.begin) return MakeError("bake: bad point range");
  const size_t count = range.end - range.begin;
  if (Status s = options.Validate(); !s) return s;
  if (coefficients.size() != count * size_t(options.Coefficients()) || occlusion.size() != count)
    return MakeError("bake: output arrays have the wrong size");
  return BakeStrided(scene, points, range, options, coefficients.data(), size_t(options.Coefficients()),
                     occlusion.data(), 1, progress);
}

Status Bake(const Scene& scene, const BakePoints& points, PointRange range, const BakeOptions& options,
            const BakeOutput& output, ProgressBar* progress) {
  if (Status s = options.Validate(); !s) return s;
  if (!output.coefficients || !output.occlusion || output.stride < size_t(options.Coefficients()))
    return MakeError("bake: bad output layout");
  return BakeStrided(scene, points, range, options, output.coefficients, output.stride, output.occlusion,
                     output.stride, progress);
}

Status BakeReference(const Scene& scene, const Vec3& position, const Vec3& normal, float radius,
                     const Mat4& worldToEye, const BakeOptions& options, uint64_t samples, uint64_t rngSeed,
                     std::span<double> coefficients, double& occlusion) {
  if (Status s = options.Validate(); !s) return s;
  const int nc = options.Coefficients();
  if (coefficients.size() != size_t(nc) || samples == 0) return MakeError("reference: bad arguments");
  std::mt19937_64 rng(rngSeed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const DVec3 n = glm::normalize(DVec3(normal));
  const DMat3 toFrame = options.frame == BakeFrame::Eye ? DMat3(Mat3(worldToEye)) : DMat3(1.0);
  std::vector<double> y(static_cast<size_t>(nc)), acc(static_cast<size_t>(nc), 0.0);
  uint64_t blocked = 0;
  for (uint64_t s = 0; s < samples; ++s) {
    // Uniform on the sphere; for the hemisphere mirror into the normal's side.
    const double zz = 1 - 2 * u(rng), phi = 2 * kPi * u(rng), rr = std::sqrt(std::max(0.0, 1 - zz * zz));
    DVec3 d(rr * std::cos(phi), rr * std::sin(phi), zz);
    if (options.hemisphere && glm::dot(d, n) < 0) d = -d;
    Ray ray(position, Vec3(d), PointBias(options, radius), options.maxDistance);
    const bool visible = !scene.Occluded(ray);
    blocked += !visible;
    if (!visible) continue;
    const double f = options.transfer == Transfer::Diffuse ? std::max(glm::dot(d, n), 0.0) : 1.0;
    ShEvalGeneric(options.bands, glm::normalize(toFrame * d), y.data());
    for (int i = 0; i < nc; ++i) acc[i] += f * y[i];
  }
  const double weight = (options.hemisphere ? 2 * kPi : 4 * kPi) / double(samples);
  for (int i = 0; i < nc; ++i) coefficients[i] = acc[i] * weight;
  occlusion = double(blocked) / double(samples);
  return {};
}

}  // namespace shl
