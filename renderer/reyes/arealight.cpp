#include "renderer/reyes/arealight.h"

#include <algorithm>
#include <cmath>

#include "renderer/reyes/rayscene.h"
#include "renderer/reyes/raytracing.h"
#include "renderer/reyes/traceshadeops.h"
#include "shadeops/sh/sampling.h"
#include "util/random.h"

namespace shl::reyes {

AreaLightSettings AreaLightSettingsOf(const Attributes& a) {
  AreaLightSettings s;
  if (auto it = a.userAttributes.find("light:nsamples"); it != a.userAttributes.end() && !it->second.f.empty()) {
    const float n = it->second.f[0];
    s.samples = std::isfinite(n) ? int(std::clamp(n, 1.0f, float(kMaxAreaLightSamples))) : 1;
  }
  if (auto it = a.userAttributes.find("light:shadows"); it != a.userAttributes.end()) {
    if (!it->second.s.empty()) s.shadows = it->second.s[0] == "on";
    else if (!it->second.f.empty()) s.shadows = it->second.f[0] != 0;
  }
  return s;
}

namespace {

// |dP/ds x dP/dt| of a bilinear cell at (s, t), and the cross product.
Vec3 CellCross(const Vec3& ab, const Vec3& ac, const Vec3& e, float s, float t) {
  return glm::cross(ab + t * e, ac + s * e);
}

}  // namespace

std::shared_ptr<const AreaLightSurface> AreaLightSurface::Build(const Light& light) {
  auto out = std::make_shared<AreaLightSurface>();
  for (const Primitive* p : light.geometry) {
    if (!p || !p->attributes) continue;
    if (out->cells_.empty()) out->settings = AreaLightSettingsOf(*p->attributes);
    ForEachRayLattice(*p, [&](const RayLattice& l) {
      const int k = l.cells + 1;
      for (int j = 0; j < l.cells; ++j)
        for (int i = 0; i < l.cells; ++i) {
          const Vec3 a = l.points[size_t(j * k + i)], b = l.points[size_t(j * k + i + 1)];
          const Vec3 c = l.points[size_t((j + 1) * k + i)], d = l.points[size_t((j + 1) * k + i + 1)];
          Cell cell{a, b - a, c - a, a - b - c + d, 0, l.flip};
          // The cell's area: 2 x 2 Gauss points (exact for planar cells,
          // whose area density is linear in s and t).
          const float g0 = 0.5f - 0.5f / std::sqrt(3.0f), g1 = 0.5f + 0.5f / std::sqrt(3.0f);
          for (float s : {g0, g1})
            for (float t : {g0, g1}) cell.area += 0.25f * glm::length(CellCross(cell.ab, cell.ac, cell.e, s, t));
          if (!(cell.area > 0) || !std::isfinite(cell.area)) continue;
          out->area_ += cell.area;
          out->cells_.push_back(cell);
          out->cdf_.push_back(out->area_);
        }
    });
  }
  if (out->cells_.empty()) return nullptr;
  for (double& c : out->cdf_) c /= out->area_;
  out->cdf_.back() = 1;
  return out;
}

void AreaLightSurface::Sample(float u1, float u2, Vec3& p, Vec3& n, float& weight) const {
  const size_t c = std::min(size_t(std::upper_bound(cdf_.begin(), cdf_.end(), double(u1)) - cdf_.begin()),
                            cells_.size() - 1);
  const double lo = c ? cdf_[c - 1] : 0.0, width = cdf_[c] - lo;
  const float s = width > 0 ? float(std::clamp((double(u1) - lo) / width, 0.0, 1.0)) : 0.5f;
  const Cell& cell = cells_[c];
  p = cell.a + s * cell.ab + u2 * cell.ac + s * u2 * cell.e;
  const Vec3 cross = CellCross(cell.ab, cell.ac, cell.e, s, u2);
  const float j = glm::length(cross);
  weight = j / cell.area;
  // At a degenerate corner (a disk's centre) the normal of the cell's middle.
  const Vec3 dir = j > 0 ? cross / j : glm::normalize(CellCross(cell.ab, cell.ac, cell.e, 0.5f, 0.5f));
  n = cell.flip ? -dir : dir;
}

void GridAreaLight::Place(const sl::IlluminanceQuery& q, int k, float* P, float* N) const {
  const int samples = Samples();
  weights_.assign(size_t(q.n), 0.0f);
  times_.assign(size_t(q.n), 0.0f);
  // Sample k's Hammersley point, the same for every surface point before
  // each point's own shift.
  const float h1 = (float(k) + 0.5f) / float(samples), h2 = float(RadicalInverse(uint64_t(k), 2));
  const float h3 = float(RadicalInverse(uint64_t(k), 3));  // the shadow ray's time
  const uint64_t gridSeed = grid_ ? grid_->randomSeed : 0;
  for (int i = 0; i < q.n; ++i) {
    if (q.mask && !q.mask[i]) continue;
    SplitMix64 rng{SplitMix64{gridSeed ^ (uint64_t(uint32_t(i)) << 20) ^ salt_}.Next()};
    float u1 = h1 + rng.UniformFloat(), u2 = h2 + rng.UniformFloat();
    u1 -= std::floor(u1), u2 -= std::floor(u2);
    const float time = h3 + rng.UniformFloat();
    times_[size_t(i)] = time - std::floor(time);
    Vec3 p, n;
    surface_.Sample(u1, u2, p, n, weights_[size_t(i)]);
    for (int c = 0; c < 3; ++c) P[size_t(i) * 3 + c] = p[c], N[size_t(i) * 3 + c] = n[c];
  }
}

Status GridAreaLight::Weigh(const sl::IlluminanceQuery& q, int k, const float* P, float* Cl) const {
  const float scale = 1.0f / float(Samples());
  for (int i = 0; i < q.n; ++i)
    for (int c = 0; c < 3; ++c) Cl[size_t(i) * 3 + c] *= weights_[size_t(i)] * scale;
  if (!surface_.settings.shadows || !rays_) return {};
  // Occlusion rays from each lit surface point to its sample point, stopping
  // short of the light's own surface.
  std::vector<Ray> batch;
  std::vector<int> owner;
  for (int i = 0; i < q.n; ++i) {
    if ((q.mask && !q.mask[i]) || (Cl[size_t(i) * 3] == 0 && Cl[size_t(i) * 3 + 1] == 0 && Cl[size_t(i) * 3 + 2] == 0))
      continue;
    const float* ps = q.P + size_t(i) * size_t(q.pointStride);
    const Vec3 from(ps[0], ps[1], ps[2]), to(P[size_t(i) * 3], P[size_t(i) * 3 + 1], P[size_t(i) * 3 + 2]);
    const Vec3 d = to - from;
    const float dist = glm::length(d);
    if (!(dist > 0) || !std::isfinite(dist)) continue;
    const float bias = MicropolygonBias(grid_, i);
    const float far = dist - std::max(bias, 1e-4f * dist);
    if (far <= bias) continue;
    batch.emplace_back(from, d / dist, bias, far);
    batch.back().time = times_[size_t(i)];
    owner.push_back(i);
  }
  if (rays_->AnyTransmissive() && frame_) {
    // Partly transparent occluders: each ray's light is scaled by what
    // passes through them, as transmission() and shadow("raytrace") take it.
    std::vector<Vec3> T;
    const TraceCall call{*rays_, *frame_, grid_, q.n, nullptr};
    if (Status s = TransmittanceAlong(call, batch, salt_ * 0x9E3779B97F4A7C15ull + uint64_t(k), T); !s.ok()) return s;
    for (size_t r = 0; r < batch.size(); ++r)
      for (int c = 0; c < 3; ++c) Cl[size_t(owner[r]) * 3 + c] *= T[r][c];
    return {};
  }
  rays_->OccludedInPlace(batch, RayKind::Transmission);  // shadow rays (--- raykinds); only Blocked() is read
  for (size_t r = 0; r < batch.size(); ++r)
    if (batch[r].Blocked())
      for (int c = 0; c < 3; ++c) Cl[size_t(owner[r]) * 3 + c] = 0;
  return {};
}

}  // namespace shl::reyes
