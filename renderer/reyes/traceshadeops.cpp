#include "renderer/reyes/traceshadeops.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "renderer/reyes/hitshading.h"
#include "renderer/reyes/raysampling.h"
#include "renderer/sl/builtins.h"
#include "renderer/sl/texturing.h"

namespace shl::reyes {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// The rays of many points, traced kRaysPerStream at a time; each ray adds
// its colour to its point's sum (so one point's rays may span streams).
struct RayBatch {
  std::vector<Ray> rays;
  std::vector<int> owner;
  void Add(int point, const Ray& r) { rays.push_back(r), owner.push_back(point); }
  bool Full() const { return rays.size() >= size_t(kRaysPerStream); }
  void Clear() { rays.clear(), owner.clear(); }
};

// Per-point sums of colours and ray counts (WriteMeans writes the means).
struct Accumulator {
  std::vector<float> sum;
  std::vector<int> count;
  explicit Accumulator(int n) : sum(size_t(n) * 3, 0.f), count(size_t(n), 0) {}
  void Add(int i, const float* c) {
    for (int k = 0; k < 3; ++k) sum[size_t(i) * 3 + k] += c[k];
  }
};

// --- raykinds: the opacity a transmission ray takes from each valid hit
// of one pass (TransmissionHitOf): the hit objects' surface shaders' Oi,
// run on all of the pass's hits on them at once (ShadeHits), their Opacity
// attribute, or 1. Inside a shader run at a hit the attribute stands in for
// the shader.
Status HitOpacities(const TraceCall& c, std::span<const Ray> batch, std::span<const size_t> live,
                    std::span<const Hit> hits, uint64_t seed, std::vector<Vec3>& opacity) {
  opacity.assign(hits.size(), Vec3(1));
  std::vector<GatherHit> shade;
  std::vector<size_t> shadeSlot;
  for (size_t j = 0; j < hits.size(); ++j) {
    if (!hits[j].Valid()) continue;
    const Attributes* a = c.rays.AttributesOf(hits[j].geometry);
    if (!a) continue;
    const TransmissionHit mode = c.rays.TransmissionHitOfGeometry(hits[j].geometry);
    if (mode == TransmissionHit::Opaque) continue;
    if (mode == TransmissionHit::Shader && a->surface && a->surface->program && !ShadingHits()) {
      shade.push_back({int(j), batch[live[j]], hits[j]});
      shadeSlot.push_back(j);
      continue;
    }
    opacity[j] = Vec3(a->opacity[0], a->opacity[1], a->opacity[2]);
  }
  if (shade.empty()) return {};
  HitShading shaded;
  shaded.opacityOnly = true;  // --- lights: Oi is all this reads
  if (Status s = ShadeHits(c.rays, c.frame, shade, seed, shaded); !s.ok()) return s;
  for (size_t k = 0; k < shade.size(); ++k)
    opacity[shadeSlot[k]] = Vec3(shaded.Oi[k * 3], shaded.Oi[k * 3 + 1], shaded.Oi[k * 3 + 2]);
  return {};
}

}  // namespace

// (traceshadeops.h) At most 64 surfaces a ray; an opaque one ends it; the
// opacities as HitOpacities gives them.
Status TransmittanceAlong(const TraceCall& c, const std::vector<Ray>& batch, uint64_t seed, std::vector<Vec3>& T) {
  T.assign(batch.size(), Vec3(1));
  std::vector<Vec3> opacity;
  return WalkHitPasses(c.rays, batch, RayKind::Transmission,
                       [&](std::span<const size_t> live, std::span<const Hit> hits, std::vector<uint8_t>& past) {
                         if (Status s = HitOpacities(c, batch, live, hits, seed++, opacity); !s.ok()) return s;
                         for (size_t j = 0; j < live.size(); ++j) {
                           if (!hits[j].Valid()) continue;
                           Vec3& t = T[live[j]];
                           t *= glm::clamp(Vec3(1) - opacity[j], Vec3(0), Vec3(1));
                           past[j] = std::max({t.x, t.y, t.z}) > 1e-6f;
                           if (!past[j]) t = Vec3(0);
                         }
                         return Status{};
                       });
}

namespace {

// The cone half-angle option of trace/transmission ("samplecone", radians).
float ConeOption(const FloatOption& o, int i) {
  const float a = o.At(i, 0);
  return std::isfinite(a) ? std::clamp(a, 0.0f, float(std::numbers::pi)) : 0.0f;
}

// What a ray that hits nothing sees: the map in that direction (in
// `space`), else the colour.
struct MissEnvironment {
  std::string map, space = "world";
  const float* color = nullptr;  // "environmentcolor" (null: black)
  int colorStride = 0;
};

// Traces batch for closest hits, shades the hits (their surface shaders'
// Ci) and adds them to acc; misses add the environment. Empties batch.
Status ShadeBatch(const TraceCall& c, RayKind kind, RayBatch& batch, const MissEnvironment& env, uint64_t seed,
                  Accumulator& acc) {
  std::vector<Hit> found(batch.rays.size());
  c.rays.Intersect(batch.rays, found, kind);
  std::vector<GatherHit> hits;
  std::vector<Vec3> missDirs;
  std::vector<int> missOwner;
  for (size_t r = 0; r < batch.rays.size(); ++r) {
    const int i = batch.owner[r];
    ++acc.count[size_t(i)];
    if (found[r].Valid()) {
      hits.push_back({i, batch.rays[r], found[r]});
    } else if (!env.map.empty()) {
      missDirs.push_back(batch.rays[r].Direction()), missOwner.push_back(i);
    } else {
      const Vec3 col = env.color ? ReadVec(env.color, env.colorStride, i) : Vec3(0);
      const float v[3] = {col.x, col.y, col.z};
      acc.Add(i, v);
    }
  }
  HitShading shaded;
  if (Status s = ShadeHits(c.rays, c.frame, hits, seed, shaded); !s.ok()) return s;
  for (size_t k = 0; k < hits.size(); ++k) acc.Add(hits[k].point, &shaded.Ci[k * 3]);
  std::vector<float> envColors;
  if (Status s = EnvironmentColors(c.frame, env.map, env.space, missDirs, envColors); !s.ok()) return s;
  for (size_t k = 0; k < missOwner.size(); ++k) acc.Add(missOwner[k], &envColors[k * 3]);
  batch.Clear();
  return {};
}

// The means of acc to out (3 floats per active point; `none` where a point
// traced no ray).
void WriteMeans(const TraceCall& c, const Accumulator& acc, const Vec3& none, float* out) {
  for (int i = 0; i < c.n; ++i) {
    if (!c.Active(i)) continue;
    const int n = acc.count[size_t(i)];
    for (int k = 0; k < 3; ++k) out[size_t(i) * 3 + k] = n > 0 ? acc.sum[size_t(i) * 3 + k] / float(n) : none[k];
  }
}

bool HasPositional(const std::vector<sl::NamedArg>& args, size_t count) {
  if (args.size() < count) return false;
  for (size_t k = 0; k < count; ++k)
    if (!args[k].f) return false;
  return true;
}

float Bias(const FloatOption& bias, const Grid* grid, int i) {
  return bias.Given() ? bias.At(i, 0) : MicropolygonBias(grid, i);
}

// The segment rays of transmission() and ray-traced shadow(): `samples`
// directions in the cone of half-angle `cone` around the way from `from` to
// `to`, each ending `bias` short of the distance between them, at times
// over the shutter when something moves (then n rays along the axis differ).
void AddSegmentRays(RayBatch& batch, int i, const Vec3& from, const Vec3& to, int samples, float cone, float bias,
                    uint64_t seed, bool moving) {
  const Vec3 d = to - from;
  const float len = glm::length(d);
  const Vec3 axis = d / len;
  if (samples == 0) return;
  const RayTimes times(moving, seed);
  if (samples == 1 || cone <= 0) {
    if (!moving) {
      batch.Add(i, Ray(from, axis, bias, std::max(bias, len - bias)));  // n equal rays: one does
      return;
    }
    for (int k = 0; k < samples; ++k) batch.Add(i, AtTime(Ray(from, axis, bias, std::max(bias, len - bias)), times(k)));
    return;
  }
  const ConeSampler sample(axis, ConeSampler::Cone(cone), false, seed);
  for (int k = 0; k < samples; ++k)
    batch.Add(i, AtTime(Ray(from, sample(k, samples), bias, std::max(bias, len - bias)), times(k)));
}

// Traces a batch of segment rays and adds each ray's transmittance.
Status TransmitBatch(const TraceCall& c, RayBatch& batch, uint64_t seed, Accumulator& acc) {
  std::vector<Vec3> T;
  if (Status s = TransmittanceAlong(c, batch.rays, seed, T); !s.ok()) return s;
  for (size_t r = 0; r < batch.rays.size(); ++r) {
    const int i = batch.owner[r];
    ++acc.count[size_t(i)];
    const float t[3] = {T[r].x, T[r].y, T[r].z};
    acc.Add(i, t);
  }
  batch.Clear();
  return {};
}

int SamplesOption(const FloatOption& o, int i) { return SampleCount(o.At(i, 1)); }

// The driver of trace() and indirectdiffuse(): add(i, emit) emits point i's
// rays and returns their count (-1: bad input, the point is black); the
// rays are traced and their hits shaded in streams, misses take env, and
// each point gets the mean. One warning per frame for bad input ("a NaN
// ... <what>") and for 0 samples.
template <class AddRays>
Status TraceShadedRays(const TraceCall& c, RayKind kind, const MissEnvironment& env, const std::string& function,
                       const std::string& what, float* out, AddRays&& add) {
  Accumulator acc(c.n);
  RayBatch batch;
  bool bad = false, none = false;
  uint64_t stream = 0;
  Status status;
  for (int i = 0; i < c.n && status.ok(); ++i) {
    if (!c.Active(i)) continue;
    const int count = add(i, [&](const Ray& r) {
      batch.Add(i, r);
      if (batch.Full() && status.ok()) status = ShadeBatch(c, kind, batch, env, ++stream, acc);
    });
    bad |= count < 0;
    none |= count == 0;
  }
  if (status.ok() && !batch.rays.empty()) status = ShadeBatch(c, kind, batch, env, ++stream, acc);
  if (!status.ok()) return status;
  if (bad)
    WarnOnce(c.frame.warnings.get(),
             function + ": a NaN, infinite or zero " + what + " or position; the result is black");
  if (none) WarnOnce(c.frame.warnings.get(), function + ": 0 samples; the result is black");
  WriteMeans(c, acc, Vec3(0), out);
  return {};
}

// shadow() called by p with "raytrace" among its strings or binding's.
bool BindingTracesShadows(const ShaderBinding* b) {
  if (!b || !b->program) return false;
  const sl::Program& p = *b->program;
  bool callsShadow = false;
  for (const std::string& call : p.calls) callsShadow |= call.rfind("shadow(", 0) == 0;
  if (!callsShadow) return false;
  for (const sl::Reg& r : p.regs)
    for (const std::string& s : r.sinit)
      if (s == "raytrace") return true;
  for (const BoundParam& bp : b->params)
    for (const std::string& s : bp.strings)
      if (s == "raytrace") return true;
  return false;
}

}  // namespace

Status EnvironmentColors(const FrameShading& frame, const std::string& map, const std::string& space,
                         const std::vector<Vec3>& dirs, std::vector<float>& colors) {
  colors.assign(dirs.size() * 3, 0.f);
  if (dirs.empty()) return {};
  Xform toSpace;  // current -> space
  if (space == "world") {
    toSpace = frame.cameraFromWorld.Inverse();
  } else if (space != "current" && space != "camera") {
    auto it = frame.spaces.find(space);
    if (it == frame.spaces.end()) return MakeError("unknown \"environmentspace\" \"" + space + "\"");
    toSpace = it->second.Inverse();
  }
  std::vector<float> d(dirs.size() * 3);
  for (size_t k = 0; k < dirs.size(); ++k) {
    const DVec3 v = toSpace.Vector(DVec3(dirs[k]));
    d[k * 3] = float(v.x), d[k * 3 + 1] = float(v.y), d[k * 3 + 2] = float(v.z);
  }
  std::string name = map;
  sl::ArgRef a[3];
  a[0].f = colors.data(), a[0].stride = 3, a[0].type = sl::BaseType::Color, a[0].varying = true;
  a[1].s = &name, a[1].type = sl::BaseType::String;
  a[2].f = d.data(), a[2].stride = 3, a[2].type = sl::BaseType::Vector, a[2].varying = true;
  sl::CallContext ctx;
  ctx.n = int(dirs.size());
  sl::EnvironmentBuiltin<1>(ctx, a, 3);
  if (!ctx.error.empty()) return MakeError(ctx.error);
  return {};
}

bool FrameTracesShadows(const std::vector<std::unique_ptr<Primitive>>& prims, const std::vector<Light>& lights) {
  for (const Light& l : lights)
    if (BindingTracesShadows(&l.shader)) return true;
  const Attributes* last = nullptr;
  for (const auto& p : prims) {
    const Attributes* a = p->attributes.get();
    if (!a || a == last) continue;
    last = a;
    if (BindingTracesShadows(a->surface.get()) || BindingTracesShadows(a->atmosphere.get())) return true;
  }
  return false;
}

Status TraceColor(const TraceCall& c, const std::vector<sl::NamedArg>& args, const std::vector<sl::NamedArg>& options,
                  float* out) {
  if (!HasPositional(args, 2)) return MakeError("expects P, R");
  const sl::NamedArg &P = args[0], &R = args[1];
  const FloatOption bias(options, "bias"), maxdist(options, "maxdist"), samplesOption(options, "samples"),
      cone(options, "samplecone");
  return TraceShadedRays(c, RayKind::Specular, {}, "trace", "direction", out, [&](int i, auto&& emit) {
    const Vec3 p = ReadVec(P.f, P.varying ? 3 : 0, i), r = ReadVec(R.f, R.varying ? 3 : 0, i);
    if (!ValidAxis(r) || !IsFinite(p)) return -1;
    const int samples = SamplesOption(samplesOption, i);
    const float b = Bias(bias, c.grid, i), far = std::max(b, maxdist.At(i, kInf)), angle = ConeOption(cone, i);
    const ConeSampler sample(glm::normalize(r), ConeSampler::Cone(angle), false, PointSeed(c.grid, i, 0x7ace));
    const RayTimes times(RaysOverShutter(c.rays.moving, c.grid), PointSeed(c.grid, i, 0x7ace));
    if (samples > 0 && angle <= 0 && !times.Moving()) emit(Ray(p, glm::normalize(r), b, far));  // n equal rays: one does
    else if (angle <= 0)
      for (int k = 0; k < samples; ++k) emit(AtTime(Ray(p, glm::normalize(r), b, far), times(k)));
    else
      for (int k = 0; k < samples; ++k) emit(AtTime(Ray(p, sample(k, samples), b, far), times(k)));
    return samples;
  });
}

Status TraceTransmission(const TraceCall& c, const std::vector<sl::NamedArg>& args,
                         const std::vector<sl::NamedArg>& options, float* out) {
  if (!HasPositional(args, 2)) return MakeError("expects Psrc, Pdst");
  const sl::NamedArg &from = args[0], &to = args[1];
  const FloatOption bias(options, "bias"), samplesOption(options, "samples"), cone(options, "samplecone");
  Accumulator acc(c.n);
  RayBatch batch;
  uint64_t stream = 0;  // seeds the hit shaders' random() per batch
  bool bad = false, none = false;
  for (int i = 0; i < c.n; ++i) {
    if (!c.Active(i)) continue;
    const Vec3 a = ReadVec(from.f, from.varying ? 3 : 0, i), b = ReadVec(to.f, to.varying ? 3 : 0, i);
    const int samples = SamplesOption(samplesOption, i);
    none |= samples == 0;
    if (!IsFinite(a) || !IsFinite(b)) {
      bad = true;
      continue;
    }
    if (!ValidAxis(b - a)) continue;  // the same point: nothing in between
    AddSegmentRays(batch, i, a, b, samples, ConeOption(cone, i), Bias(bias, c.grid, i), PointSeed(c.grid, i, 0x7a5),
                   RaysOverShutter(c.rays.moving, c.grid));
    if (batch.Full())
      if (Status s = TransmitBatch(c, batch, ++stream, acc); !s.ok()) return s;
  }
  if (!batch.rays.empty())
    if (Status s = TransmitBatch(c, batch, ++stream, acc); !s.ok()) return s;
  if (bad) WarnOnce(c.frame.warnings.get(), "transmission: a NaN or infinite point; the result is 1 (unblocked)");
  if (none) WarnOnce(c.frame.warnings.get(), "transmission: 0 samples; the result is 1 (unblocked)");
  WriteMeans(c, acc, Vec3(1), out);
  return {};
}

Status TraceShadow(const TraceCall& c, const std::vector<sl::NamedArg>& args, const std::vector<sl::NamedArg>& options,
                   float* out) {
  if (!HasPositional(args, 1)) return MakeError("expects Ps");
  const sl::NamedArg& P = args[0];
  const sl::NamedArg* L = FindOption(options, "__L");
  if (!L || !L->f) return MakeError("called without a light direction");
  const FloatOption bias(options, "bias"), samplesOption(options, "samples"), blur(options, "blur"),
      width(options, "width"), cone(options, "samplecone"), maxdist(options, "maxdist");
  Accumulator acc(c.n);
  RayBatch batch;
  uint64_t stream = 0;
  bool noLight = false, none = false;
  for (int i = 0; i < c.n; ++i) {
    if (!c.Active(i)) continue;
    const Vec3 p = ReadVec(P.f, P.varying ? 3 : 0, i), l = ReadVec(L->f, L->varying ? 3 : 0, i);
    const int samples = SamplesOption(samplesOption, i);
    none |= samples == 0;
    if (!ValidAxis(l) || !IsFinite(p)) {
      noLight = true;
      continue;
    }
    // The light at Ps - L, or at "maxdist" along -L when given (solar()).
    const Vec3 light = maxdist.Given() ? p - glm::normalize(l) * maxdist.At(i, 0) : p - l;
    if (!ValidAxis(light - p)) continue;
    const float angle = cone.Given() ? ConeOption(cone, i)
                                     : std::clamp(blur.At(i, 0) * width.At(i, 1), 0.0f, float(std::numbers::pi / 2));
    AddSegmentRays(batch, i, p, light, samples, std::isfinite(angle) ? angle : 0.0f, Bias(bias, c.grid, i),
                   PointSeed(c.grid, i, 0x5ad0),
                   RaysOverShutter(c.rays.moving, c.grid));
    if (batch.Full())
      if (Status s = TransmitBatch(c, batch, ++stream, acc); !s.ok()) return s;
  }
  if (!batch.rays.empty())
    if (Status s = TransmitBatch(c, batch, ++stream, acc); !s.ok()) return s;
  if (noLight)
    WarnOnce(c.frame.warnings.get(),
             "shadow(\"raytrace\"): no light direction (called outside illuminate/solar, or a NaN L); unshadowed");
  if (none) WarnOnce(c.frame.warnings.get(), "shadow(\"raytrace\"): 0 samples; unshadowed");
  WriteMeans(c, acc, Vec3(1), out);
  for (int i = 0; i < c.n; ++i)
    if (c.Active(i))
      for (int k = 0; k < 3; ++k) out[size_t(i) * 3 + k] = 1 - out[size_t(i) * 3 + k];
  return {};
}

Status TraceIndirectDiffuse(const TraceCall& c, const std::vector<sl::NamedArg>& args,
                            const std::vector<sl::NamedArg>& options, float* out) {
  if (!HasPositional(args, 3)) return MakeError("expects P, N, samples");
  const sl::NamedArg &P = args[0], &N = args[1], &S = args[2];
  if (ShadingHits()) {
    // A shader run at a ray's hit: one diffuse bounce is all (PRMan's
    // maxdiffusedepth 1), black without tracing, or every hit would trace
    // `samples` more rays.
    for (int i = 0; i < c.n; ++i)
      if (c.Active(i)) out[size_t(i) * 3] = out[size_t(i) * 3 + 1] = out[size_t(i) * 3 + 2] = 0;
    return {};
  }
  const FloatOption bias(options, "bias"), maxdist(options, "maxdist"), coneOption(options, "coneangle");
  MissEnvironment env;
  env.map = StringOption(options, "environmentmap", "");
  env.space = StringOption(options, "environmentspace", "world");
  if (const sl::NamedArg* o = FindOption(options, "environmentcolor"); o && o->f && o->comps == 3)
    env.color = o->f, env.colorStride = o->varying ? 3 : 0;
  return TraceShadedRays(c, RayKind::Diffuse, env, "indirectdiffuse", "normal", out, [&](int i, auto&& emit) {
    const Vec3 p = ReadVec(P.f, P.varying ? 3 : 0, i), n = ReadVec(N.f, N.varying ? 3 : 0, i);
    if (!ValidAxis(n) || !IsFinite(p)) return -1;
    const int samples = SampleCount(S.f[S.varying ? size_t(i) : 0]);
    const float b = Bias(bias, c.grid, i), far = std::max(b, maxdist.At(i, kInf));
    const ConeSampler sample(glm::normalize(n), ConeSampler::Cone(coneOption.At(i, float(std::numbers::pi / 2))), true,
                             PointSeed(c.grid, i, 0x1d1f));
    const RayTimes times(RaysOverShutter(c.rays.moving, c.grid), PointSeed(c.grid, i, 0x1d1f));
    for (int k = 0; k < samples; ++k) emit(AtTime(Ray(p, sample(k, samples), b, far), times(k)));
    return samples;
  });
}

}  // namespace shl::reyes
