#include "renderer/reyes/hitshading.h"

#include <map>

#include "renderer/reyes/raysampling.h"
#include "util/random.h"

namespace shl::reyes {

namespace {
thread_local int shadingHits = 0;  // > 0 while ShadeHits runs shaders on this thread
}  // namespace

bool ShadingHits() { return shadingHits > 0; }

Status ShadeHits(const RayScene& rays, const FrameShading& frame, std::span<const GatherHit> hits, uint64_t seed,
                 HitShading& out) {
  const size_t n = hits.size();
  out.Ci.assign(n * 3, 0.f);
  out.Oi.assign(n * 3, 0.f);
  out.values.assign(n * size_t(out.outputs.comps), 0.f);
  std::map<uint32_t, std::vector<size_t>> byGeometry;
  for (size_t k = 0; k < n; ++k)
    if (hits[k].hit.Valid()) byGeometry[hits[k].hit.geometry].push_back(k);
  if (shadingHits > 0) {
    for (const auto& [geometry, list] : byGeometry)
      if (const Attributes* a = rays.AttributesOf(geometry))
        for (size_t k : list)
          for (int c = 0; c < 3; ++c) out.Ci[k * 3 + c] = a->color[c], out.Oi[k * 3 + c] = a->opacity[c];
    return {};
  }
  ++shadingHits;
  struct Leave {
    ~Leave() { --shadingHits; }
  } leave;
  for (const auto& [geometry, list] : byGeometry) {
    const Attributes* a = rays.HitAttributesOf(geometry);  // --- raykinds: no displacement at hits
    if (!a) continue;
    Grid g;
    g.Resize(int(list.size()), 1);
    g.attributes = a;
    g.randomSeed = SplitMix64{geometry ^ (seed << 20)}.Next();
    for (size_t j = 0; j < list.size(); ++j) {
      const GatherHit& h = hits[list[j]];
      const Vec3 d = h.ray.Direction(), p = h.ray.Origin() + h.hit.t * d;
      Vec3 nn = UnitOr(h.hit.ng, -d);
      if (glm::dot(nn, d) > 0) nn = -nn;
      for (int c = 0; c < 3; ++c) {
        g.P[j * 3 + c] = p[c], g.N[j * 3 + c] = g.Ng[j * 3 + c] = nn[c], g.I[j * 3 + c] = d[c];
        g.Cs[j * 3 + c] = a->color[c], g.Os[j * 3 + c] = a->opacity[c];
      }
      // --- raykinds: the hit's own parameters, from its triangle's vertices
      if (HitSurface at; rays.HitParameters(h.hit, at)) {
        g.u[j] = at.u, g.v[j] = at.v, g.s[j] = at.s, g.t[j] = at.t;
        for (int c = 0; c < 3; ++c) g.dPdu[j * 3 + c] = at.dPdu[c], g.dPdv[j * 3 + c] = at.dPdv[c];
      }
    }
    if (Status s = ShadeGrid(g, frame, &out.outputs, out.opacityOnly); !s.ok()) return s;
    const size_t stride = size_t(out.outputs.comps);
    for (size_t j = 0; j < list.size(); ++j) {
      const size_t k = list[j];
      for (int c = 0; c < 3; ++c) out.Ci[k * 3 + c] = g.Ci[j * 3 + c], out.Oi[k * 3 + c] = g.Oi[j * 3 + c];
      for (size_t c = 0; c < stride; ++c) out.values[k * stride + c] = g.aov[j * stride + c];
    }
  }
  return {};
}

}  // namespace shl::reyes
