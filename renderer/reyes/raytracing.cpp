#include "renderer/reyes/raytracing.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "renderer/reyes/grid.h"
#include "renderer/reyes/shading.h"
#include "util/random.h"

namespace shl::reyes {

float MicropolygonBias(const Grid* g, int i) {
  if (!g || g->nu < 2 || size_t(i) * 3 + 2 >= g->dPdu.size()) return 1e-4f;
  const float* pu = &g->dPdu[size_t(i) * 3];
  const float* pv = &g->dPdv[size_t(i) * 3];
  const Vec3 d = g->du * Vec3(pu[0], pu[1], pu[2]) + g->dv * Vec3(pv[0], pv[1], pv[2]);
  const float b = 0.5f * glm::length(d);
  return std::isfinite(b) && b > 1e-6f ? b : 1e-4f;
}

namespace {

// Base-2 radical inverse (bit reversal) of k.
float RadicalInverse2(uint32_t k) {
  k = (k << 16) | (k >> 16);
  k = ((k & 0x00ff00ffu) << 8) | ((k & 0xff00ff00u) >> 8);
  k = ((k & 0x0f0f0f0fu) << 4) | ((k & 0xf0f0f0f0u) >> 4);
  k = ((k & 0x33333333u) << 2) | ((k & 0xccccccccu) >> 2);
  k = ((k & 0x55555555u) << 1) | ((k & 0xaaaaaaaau) >> 1);
  return float(k) * 0x1.0p-32f;
}

// The directions of one point: samples in the cone of half-angle `angle`
// around the unit axis, sample k of n a Hammersley point
// ((k + 1/2)/n, Phi_2(k)) shifted by the point's own random offset
// (Cranley-Patterson rotation, so neighbouring points do not share
// directions), mapped uniformly in solid angle or cosine-weighted.
class ConeSampler {
 public:
  // The cone's extent, computed once per call when the angle is uniform.
  struct Cone {
    explicit Cone(float angle)
        : sinMax(std::sin(std::clamp(angle, 0.0f, float(std::numbers::pi / 2)))),
          oneMinusCosMax(1 - std::cos(std::clamp(angle, 0.0f, float(std::numbers::pi)))), angle(angle) {}
    float sinMax, oneMinusCosMax, angle;
  };
  ConeSampler(const Vec3& axis, const Cone& cone, bool cosine, uint64_t pointSeed)
      : n_(axis), cosine_(cosine), sinMax_(cone.sinMax), oneMinusCosMax_(cone.oneMinusCosMax) {
    OrthonormalTangents(axis, t_, b_);
    SplitMix64 rng{pointSeed};
    shift1_ = rng.UniformFloat(), shift2_ = rng.UniformFloat();
  }
  Vec3 operator()(int k, int n) const {
    float u1 = (float(k) + 0.5f) / float(n) + shift1_, u2 = RadicalInverse2(uint32_t(k)) + shift2_;
    u1 -= std::floor(u1), u2 -= std::floor(u2);
    float cosT, sinT;
    if (cosine_) {
      sinT = std::sqrt(u1) * sinMax_;
      cosT = std::sqrt(std::max(0.0f, 1 - sinT * sinT));
    } else {
      cosT = 1 - u1 * oneMinusCosMax_;
      sinT = std::sqrt(std::max(0.0f, 1 - cosT * cosT));
    }
    const float phi = 2 * float(std::numbers::pi) * u2;
    return sinT * std::cos(phi) * t_ + sinT * std::sin(phi) * b_ + cosT * n_;
  }

 private:
  Vec3 n_, t_, b_;
  bool cosine_;
  float shift1_ = 0, shift2_ = 0, sinMax_ = 1, oneMinusCosMax_ = 1;
};

const sl::NamedArg* FindOption(const std::vector<sl::NamedArg>& options, const char* name) {
  for (const sl::NamedArg& o : options)
    if (o.name == name) return &o;
  return nullptr;
}

// A float option looked up once per call, read per point.
class FloatOption {
 public:
  FloatOption(const std::vector<sl::NamedArg>& options, const char* name) {
    const sl::NamedArg* o = FindOption(options, name);
    if (o && o->f && o->type != sl::BaseType::String) values_ = o->f, stride_ = o->varying ? size_t(o->comps) : 0;
  }
  bool Given() const { return values_ != nullptr; }
  float At(int i, float fallback) const { return values_ ? values_[size_t(i) * stride_] : fallback; }

 private:
  const float* values_ = nullptr;
  size_t stride_ = 0;
};

std::string StringOption(const std::vector<sl::NamedArg>& options, const char* name, const std::string& fallback) {
  const sl::NamedArg* o = FindOption(options, name);
  return o && o->s ? o->s[0] : fallback;
}

Vec3 ReadVec(const float* base, int stride, int i) {
  const float* p = base + size_t(i) * size_t(stride);
  return {p[0], p[1], p[2]};
}

Vec3 UnitOr(const Vec3& v, const Vec3& fallback) {
  const float l = glm::length(v);
  return std::isfinite(l) && l > 0 ? v / l : fallback;
}

// The per-point seed of ray directions: the grid's random seed and the index.
uint64_t PointSeed(const Grid* g, int i, uint64_t salt) {
  return SplitMix64{(g ? g->randomSeed : 0) ^ (uint64_t(uint32_t(i)) << 20) ^ salt}.Next();
}

constexpr int kRaysPerStream = 4096;

// Embree's geometric normal of a triangle (v0, v1, v2) points the way of
// the winding normal (v1 - v0) x (v2 - v0) (checked by the hitsides test:
// a Disk's Ng is +z, ReverseOrientation turns it).
constexpr float kEmbreeNormalSign = 1;

// "hitsides": which sides of a surface block a ray.
enum class Sides { Both, Front, Back };

// Occlusion counting only hits on the given side: closest hits, stepping
// past those on the other side (at most 64 of them).
bool OccludedFromSide(const Scene& scene, Ray ray, Sides sides) {
  for (int step = 0; step < 64 && ray.tnear < ray.tfar; ++step) {
    const Hit h = scene.Intersect(ray);
    if (!h.Valid()) return false;
    const bool front = kEmbreeNormalSign * glm::dot(h.ng, ray.Direction()) < 0;
    if (front == (sides == Sides::Front)) return true;
    ray.tnear = h.t + std::max(1e-5f * h.t, 1e-6f);
  }
  return false;
}

}  // namespace

Status TraceOcclusion(const RayScene& rays, const Grid* grid, int n, const uint8_t* mask,
                      const std::vector<sl::NamedArg>& args, const std::vector<sl::NamedArg>& options, float* out) {
  if (args.size() < 3 || !args[0].f || !args[1].f || !args[2].f) return MakeError("expects P, N, samples");
  const std::string sideName = StringOption(options, "hitsides", "both");
  if (sideName != "both" && sideName != "front" && sideName != "back")
    return MakeError("\"hitsides\" \"" + sideName + "\" is not one of front, back, both");
  const Sides sides = sideName == "front" ? Sides::Front : sideName == "back" ? Sides::Back : Sides::Both;
  const sl::NamedArg &P = args[0], &N = args[1], &S = args[2];
  const FloatOption maxdistOption(options, "maxdist"), coneOption(options, "coneangle"), biasOption(options, "bias");
  const ConeSampler::Cone cone(coneOption.At(0, float(std::numbers::pi / 2)));
  const int pStride = P.varying ? 3 : 0, nStride = N.varying ? 3 : 0;
  std::vector<Ray> batch;
  std::vector<std::pair<int, int>> owners;  // (point, rays) in batch order
  auto flush = [&] {
    if (sides == Sides::Both) {
      rays.Occluded(batch);
    } else {
      rays.raysTraced.fetch_add(int64_t(batch.size()), std::memory_order_relaxed);
      for (Ray& r : batch)
        if (OccludedFromSide(rays.scene(), r, sides)) r.tfar = -std::numeric_limits<float>::infinity();
    }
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
        for (const Ray& r : chunk) blocked += sides == Sides::Both ? r.Blocked() : OccludedFromSide(rays.scene(), r, sides);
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

namespace {
thread_local int shadingHits = 0;  // > 0 while ShadeGatherHits runs shaders on this thread
}  // namespace

bool GatherShadesHits(const sl::GatherQuery& q) {
  if (shadingHits > 0) return false;
  for (const sl::NamedArg& o : q.options)
    if (o.isOutput && o.out && (o.name == "surface:Ci" || o.name == "surface:Oi")) return true;
  return false;
}

Status TraceGather(const RayScene& rays, const Grid* grid, const sl::GatherQuery& q, uint8_t* hit,
                   std::vector<GatherHit>* hits) {
  const std::string distribution = StringOption(q.options, "distribution", "cosine");
  if (distribution != "cosine" && distribution != "uniform")
    return MakeError("gather: unknown \"distribution\" \"" + distribution + "\" (cosine or uniform)");
  const bool cosine = distribution == "cosine";
  // Outputs: only ray:direction needs no closest hit (shBake.sl's case): then
  // an occlusion stream does.
  bool needHit = false;
  for (const sl::NamedArg& o : q.options)
    if (o.isOutput && o.out && o.name != "ray:direction") needHit = true;
  const FloatOption maxdistOption(q.options, "maxdist"), biasOption(q.options, "bias");
  const ConeSampler::Cone cone(q.angle);
  const int samples = std::max(1, q.samples);
  std::vector<Ray> batch;
  std::vector<int> owner;
  for (int i = 0; i < q.n; ++i) {
    if (q.mask && !q.mask[i]) continue;
    const Vec3 p = ReadVec(q.P, q.pStride, i);
    const Vec3 axis = UnitOr(ReadVec(q.dir, q.dirStride, i), Vec3(0, 0, 1));
    const float maxdist = maxdistOption.At(i, std::numeric_limits<float>::infinity());
    const float bias = biasOption.Given() ? biasOption.At(i, 0) : MicropolygonBias(grid, i);
    const Vec3 d = ConeSampler(axis, cone, cosine, PointSeed(grid, i, 0x6a7))(q.sample, samples);
    batch.emplace_back(p, d, bias, std::max(maxdist, bias));
    owner.push_back(i);
  }
  auto write = [](const sl::NamedArg& o, int i, const float* v) {
    float* dst = o.out + (o.varying ? size_t(i) * size_t(o.comps) : 0);
    for (int c = 0; c < o.comps; ++c) dst[c] = v[std::min(c, 2)];
  };
  if (!needHit) rays.Occluded(batch);
  else rays.raysTraced.fetch_add(int64_t(batch.size()), std::memory_order_relaxed);
  for (size_t r = 0; r < batch.size(); ++r) {
    const int i = owner[r];
    const Ray& ray = batch[r];
    const Vec3 d = ray.Direction();
    Hit h;
    const bool blocked = needHit ? (h = rays.scene().Intersect(ray)).Valid() : ray.Blocked();
    hit[i] = blocked;
    if (blocked && hits) hits->push_back({i, ray, h});
    for (const sl::NamedArg& o : q.options) {
      if (!o.isOutput || !o.out || o.type == sl::BaseType::String) continue;
      if (o.name == "ray:direction") {
        const float v[3] = {d.x, d.y, d.z};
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
  std::map<uint32_t, std::vector<const GatherHit*>> byGeometry;
  for (const GatherHit& h : hits) byGeometry[h.hit.geometry].push_back(&h);
  ++shadingHits;
  struct Leave {
    ~Leave() { --shadingHits; }
  } leave;
  for (const auto& [geometry, list] : byGeometry) {
    const Attributes* a = rays.AttributesOf(geometry);
    if (!a) continue;
    // One row of points: P the hit, N and Ng the normal facing the ray, I
    // the ray's direction; no parametric derivatives.
    Grid g;
    g.Resize(int(list.size()), 1);
    g.attributes = a;
    g.randomSeed = SplitMix64{geometry ^ uint64_t(q.sample) << 32}.Next();
    for (size_t k = 0; k < list.size(); ++k) {
      const Ray& r = list[k]->ray;
      const Vec3 d = r.Direction(), p = r.Origin() + list[k]->hit.t * d;
      Vec3 n = UnitOr(list[k]->hit.ng, -d);
      if (glm::dot(n, d) > 0) n = -n;
      for (int c = 0; c < 3; ++c) {
        g.P[k * 3 + c] = p[c], g.N[k * 3 + c] = g.Ng[k * 3 + c] = n[c], g.I[k * 3 + c] = d[c];
        g.Cs[k * 3 + c] = a->color[c], g.Os[k * 3 + c] = a->opacity[c];
      }
    }
    if (Status s = ShadeGrid(g, frame); !s.ok()) return s;
    for (const sl::NamedArg& o : q.options) {
      if (!o.isOutput || !o.out || (o.name != "surface:Ci" && o.name != "surface:Oi")) continue;
      const std::vector<float>& v = o.name == "surface:Ci" ? g.Ci : g.Oi;
      for (size_t k = 0; k < list.size(); ++k) {
        float* dst = o.out + (o.varying ? size_t(list[k]->point) * size_t(o.comps) : 0);
        for (int c = 0; c < o.comps; ++c) dst[c] = v[k * 3 + size_t(std::min(c, 2))];
      }
    }
  }
  return {};
}

}  // namespace shl::reyes
