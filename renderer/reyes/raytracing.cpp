#include "renderer/reyes/raytracing.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <map>
#include <numbers>

#include "renderer/reyes/grid.h"
#include "renderer/reyes/hitshading.h"
#include "renderer/reyes/hitsides.h"
#include "renderer/reyes/raysampling.h"
#include "renderer/reyes/shading.h"
#include "util/random.h"

namespace shl::reyes {

void WalkHits(const RayScene& rays, std::span<const Ray> batch, const std::function<bool(size_t, const Hit&)>& visit) {
  rays.raysTraced.fetch_add(int64_t(batch.size()), std::memory_order_relaxed);
  std::vector<Ray> walk(batch.begin(), batch.end());
  std::vector<size_t> live(batch.size()), next;
  for (size_t k = 0; k < live.size(); ++k) live[k] = k;
  std::vector<Ray> step;
  std::vector<Hit> hits;
  for (int pass = 0; pass < 64 && !live.empty(); ++pass) {
    step.clear();
    for (size_t k : live) step.push_back(walk[k]);
    hits.resize(step.size());
    rays.scene().Intersect(step, hits);
    next.clear();
    for (size_t j = 0; j < live.size(); ++j) {
      const size_t k = live[j];
      if (!hits[j].Valid() || !visit(k, hits[j])) continue;
      walk[k].tnear = hits[j].t + std::max(1e-5f * hits[j].t, 1e-6f);
      if (walk[k].tnear < walk[k].tfar) next.push_back(k);
    }
    live.swap(next);
  }
}

float MicropolygonBias(const Grid* g, int i) {
  if (!g || g->nu < 2 || size_t(i) * 3 + 2 >= g->dPdu.size()) return 1e-4f;
  const float* pu = &g->dPdu[size_t(i) * 3];
  const float* pv = &g->dPdv[size_t(i) * 3];
  const Vec3 d = g->du * Vec3(pu[0], pu[1], pu[2]) + g->dv * Vec3(pv[0], pv[1], pv[2]);
  const float b = 0.5f * glm::length(d);
  return std::isfinite(b) && b > 1e-6f ? b : 1e-4f;
}

namespace {


// Embree's geometric normal of a triangle (v0, v1, v2) points the way of
// the winding normal (v1 - v0) x (v2 - v0) (checked by the hitsides test:
// a Disk's Ng is +z, ReverseOrientation turns it).
constexpr float kEmbreeNormalSign = 1;

using Sides = HitSides;  // which sides of a surface block a ray (hitsides.h)

// Occlusion counting only hits on the given side, for a stream of rays,
// stepping past those on the other side. Blocked rays get a negative tfar,
// as Occluded sets it.
void OccludedFromSide(const RayScene& rays, std::span<Ray> batch, Sides sides) {
  WalkHits(rays, batch, [&](size_t k, const Hit& h) {
    const bool front = kEmbreeNormalSign * glm::dot(h.ng, batch[k].Direction()) < 0;
    if (front != (sides == Sides::Front)) return true;
    batch[k].tfar = -std::numeric_limits<float>::infinity();
    return false;
  });
}

}  // namespace

Status TraceOcclusion(const RayScene& rays, const Grid* grid, int n, const uint8_t* mask,
                      const std::vector<sl::NamedArg>& args, const std::vector<sl::NamedArg>& options, float* out) {
  if (args.size() < 3 || !args[0].f || !args[1].f || !args[2].f) return MakeError("expects P, N, samples");
  const Expected<Sides> hitsides = ReadHitsides(options);
  if (!hitsides) return MakeError(hitsides.message());
  const Sides sides = *hitsides;
  const sl::NamedArg &P = args[0], &N = args[1], &S = args[2];
  const FloatOption maxdistOption(options, "maxdist"), coneOption(options, "coneangle"), biasOption(options, "bias");
  const ConeSampler::Cone cone(coneOption.At(0, float(std::numbers::pi / 2)));
  const int pStride = P.varying ? 3 : 0, nStride = N.varying ? 3 : 0;
  std::vector<Ray> batch;
  std::vector<std::pair<int, int>> owners;  // (point, rays) in batch order
  auto flush = [&] {
    if (sides == Sides::Both) rays.Occluded(batch);
    else OccludedFromSide(rays, batch, sides);
    size_t r = 0;
    for (auto [i, count] : owners) {
      int blocked = 0;
      for (int k = 0; k < count; ++k) blocked += batch[r++].Blocked();
      out[i] = count > 0 ? float(blocked) / float(count) : 0.0f;
    }
    batch.clear(), owners.clear();
  };
  for (int i = 0; i < n; ++i) {
    if (mask && !mask[i]) continue;
    const float samplesF = S.f[S.varying ? size_t(i) : 0];
    const int samples = std::isfinite(samplesF) ? int(std::clamp(samplesF, 0.0f, float(1 << 20))) : 0;
    const Vec3 p = ReadVec(P.f, pStride, i);
    const Vec3 axis = UnitOr(ReadVec(N.f, nStride, i), Vec3(0, 0, 1));
    const float maxdist = maxdistOption.At(i, std::numeric_limits<float>::infinity());
    const float angle = coneOption.At(i, float(std::numbers::pi / 2));
    const float bias = biasOption.Given() ? biasOption.At(i, 0) : MicropolygonBias(grid, i);
    const ConeSampler sample(axis, angle == cone.angle ? cone : ConeSampler::Cone(angle), true,
                             PointSeed(grid, i, 0x0cc1));
    if (samples > kRaysPerStream) {
      // A huge sample count: this point alone, in streams of kRaysPerStream.
      int blocked = 0;
      for (int k0 = 0; k0 < samples; k0 += kRaysPerStream) {
        std::vector<Ray> chunk;
        for (int k = k0; k < std::min(samples, k0 + kRaysPerStream); ++k)
          chunk.emplace_back(p, sample(k, samples), bias, std::max(maxdist, bias));
        if (sides == Sides::Both) rays.Occluded(chunk);
        else OccludedFromSide(rays, chunk, sides);
        for (const Ray& r : chunk) blocked += r.Blocked();
      }
      out[i] = float(blocked) / float(samples);
      continue;
    }
    owners.push_back({i, samples});
    for (int k = 0; k < samples; ++k)
      batch.emplace_back(p, sample(k, samples), bias, std::max(maxdist, bias));
    if (batch.size() >= kRaysPerStream) flush();
  }
  if (!owners.empty()) flush();
  return {};
}

bool GatherShadesHits(const sl::GatherQuery& q) {
  if (ShadingHits()) return false;
  for (const sl::NamedArg& o : q.options)
    if (o.isOutput && o.out && o.name.rfind("surface:", 0) == 0) return true;
  return false;
}

Status TraceGather(const RayScene& rays, const Grid* grid, const sl::GatherQuery& q, uint8_t* hit,
                   std::vector<GatherHit>* hits, OnceWarnings* warnings) {
  const std::string distribution = StringOption(q.options, "distribution", "cosine");
  if (distribution != "cosine" && distribution != "uniform")
    return MakeError("gather: unknown \"distribution\" \"" + distribution + "\" (cosine or uniform)");
  const bool cosine = distribution == "cosine";
  // Outputs: only ray:direction and ray:origin need no closest hit
  // (shBake.sl's case): then an occlusion stream does.
  bool needHit = false;
  for (const sl::NamedArg& o : q.options)
    if (o.isOutput && o.out && o.name != "ray:direction" && o.name != "ray:origin") needHit = true;
  const FloatOption maxdistOption(q.options, "maxdist"), biasOption(q.options, "bias"),
      samplebaseOption(q.options, "samplebase");
  const ConeSampler::Cone cone(q.angle);
  const int samples = std::max(1, q.samples);
  std::vector<Ray> batch;
  std::vector<int> owner;
  bool badAxis = false;
  for (int i = 0; i < q.n; ++i) {
    if (q.mask && !q.mask[i]) continue;
    Vec3 p = ReadVec(q.P, q.pStride, i);
    const Vec3 dir = ReadVec(q.dir, q.dirStride, i);
    const float maxdist = maxdistOption.At(i, std::numeric_limits<float>::infinity());
    const float bias = biasOption.Given() ? biasOption.At(i, 0) : MicropolygonBias(grid, i);
    const uint64_t seed = PointSeed(grid, i, 0x6a7);
    if (!ValidAxis(dir) || !IsFinite(p)) {
      // A NaN, infinite or zero direction (or origin): the ray misses.
      badAxis = true;
      batch.emplace_back(IsFinite(p) ? p : Vec3(0), Vec3(0, 0, 1), 1.f, 0.f);
      owner.push_back(i);
      continue;
    }
    const Vec3 d = ConeSampler(glm::normalize(dir), cone, cosine, seed)(q.sample, samples);
    if (const float base = samplebaseOption.At(i, 0); base != 0) p += SampleBaseOffset(grid, i, base, seed, q.sample);
    batch.emplace_back(p, d, bias, std::max(maxdist, bias));
    owner.push_back(i);
  }
  if (badAxis) WarnOnce(warnings, "gather: a NaN, infinite or zero direction or position; its rays miss");
  auto write = [](const sl::NamedArg& o, int i, const float* v) {
    float* dst = o.out + (o.varying ? size_t(i) * size_t(o.comps) : 0);
    for (int c = 0; c < o.comps; ++c) dst[c] = v[std::min(c, 2)];
  };
  std::vector<Hit> found;
  if (!needHit) {
    rays.Occluded(batch);
  } else {
    found.resize(batch.size());
    rays.Intersect(batch, found);
  }
  for (size_t r = 0; r < batch.size(); ++r) {
    const int i = owner[r];
    const Ray& ray = batch[r];
    const Vec3 d = ray.Direction();
    const Hit h = needHit ? found[r] : Hit{};
    const bool blocked = needHit ? h.Valid() : ray.Blocked();
    hit[i] = blocked;
    if (blocked && hits) hits->push_back({i, ray, h});
    for (const sl::NamedArg& o : q.options) {
      if (!o.isOutput || !o.out || o.type == sl::BaseType::String) continue;
      if (o.name == "ray:direction" || o.name == "ray:origin") {
        const Vec3 v3 = o.name == "ray:direction" ? d : ray.Origin();
        const float v[3] = {v3.x, v3.y, v3.z};
        write(o, i, v);
        continue;
      }
      if (!blocked) continue;
      const Attributes* a = rays.AttributesOf(h.geometry);
      if (o.name == "ray:length") {
        write(o, i, &h.t);
      } else if (o.name == "primitive:P") {
        const Vec3 p = ray.Origin() + h.t * d;
        const float v[3] = {p.x, p.y, p.z};
        write(o, i, v);
      } else if (o.name == "primitive:N" || o.name == "primitive:Ng") {
        Vec3 nn = UnitOr(h.ng, -d);
        if (glm::dot(nn, d) > 0) nn = -nn;  // facing the ray's origin
        const float v[3] = {nn.x, nn.y, nn.z};
        write(o, i, v);
      } else if ((o.name == "surface:Ci" || o.name == "primitive:Cs") && a) {
        write(o, i, a->color);
      } else if ((o.name == "surface:Oi" || o.name == "primitive:Os") && a) {
        write(o, i, a->opacity);
      }
    }
  }
  return {};
}

Status ShadeGatherHits(const RayScene& rays, const FrameShading& frame, const sl::GatherQuery& q,
                       const std::vector<GatherHit>& hits) {
  // "surface:Ci"/"surface:Oi" are the shader's results; any other
  // "surface:name" the shader's output variable (or global) of that name.
  HitShading shaded;
  for (const sl::NamedArg& o : q.options)
    if (o.isOutput && o.out && o.name.rfind("surface:", 0) == 0 && o.name != "surface:Ci" && o.name != "surface:Oi" &&
        o.type != sl::BaseType::String)
      shaded.outputs.Add(ChannelDecl{o.name.substr(8), "", o.comps});
  if (Status s = ShadeHits(rays, frame, hits, uint64_t(q.sample) << 12, shaded); !s.ok()) return s;
  for (const sl::NamedArg& o : q.options) {
    if (!o.isOutput || !o.out || o.name.rfind("surface:", 0) != 0 || o.type == sl::BaseType::String) continue;
    const bool ci = o.name == "surface:Ci", oi = o.name == "surface:Oi";
    const int offset = ci || oi ? 0 : shaded.outputs.Offset(o.name.substr(8), 0);
    if (offset < 0) continue;
    const std::vector<float>& v = ci ? shaded.Ci : oi ? shaded.Oi : shaded.values;
    const size_t stride = ci || oi ? 3 : size_t(shaded.outputs.comps);
    for (size_t k = 0; k < hits.size(); ++k) {
      float* dst = o.out + (o.varying ? size_t(hits[k].point) * size_t(o.comps) : 0);
      for (int c = 0; c < o.comps; ++c) dst[c] = v[k * stride + size_t(offset) + size_t(ci || oi ? std::min(c, 2) : c)];
    }
  }
  return {};
}

}  // namespace shl::reyes
