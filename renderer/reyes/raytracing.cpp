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
#include "renderer/reyes/traceshadeops.h"
#include "util/random.h"

namespace shl::reyes {

Status WalkHitPasses(const RayScene& rays, std::span<const Ray> batch, RayKind kind, const HitPassVisitor& visit) {
  rays.raysTraced.fetch_add(int64_t(batch.size()), std::memory_order_relaxed);
  std::vector<Ray> walk(batch.begin(), batch.end());
  std::vector<size_t> live(batch.size()), next;
  for (size_t k = 0; k < live.size(); ++k) live[k] = k;
  std::vector<Ray> step;
  std::vector<Hit> hits;
  std::vector<uint8_t> past;
  for (int pass = 0; pass < 64 && !live.empty(); ++pass) {
    step.clear();
    for (size_t k : live) step.push_back(walk[k]);
    hits.resize(step.size());
    rays.Intersect(step, hits, kind, false);  // counted once above
    past.assign(live.size(), 0);
    if (Status s = visit(live, hits, past); !s.ok()) return s;
    next.clear();
    for (size_t j = 0; j < live.size(); ++j) {
      const size_t k = live[j];
      if (!hits[j].Valid() || !past[j]) continue;
      walk[k].tnear = hits[j].t + std::max(1e-5f * hits[j].t, 1e-6f);
      if (walk[k].tnear < walk[k].tfar) next.push_back(k);
    }
    live.swap(next);
  }
  return {};
}

void WalkHits(const RayScene& rays, std::span<const Ray> batch, RayKind kind,
              const std::function<bool(size_t, const Hit&)>& visit) {
  (void)WalkHitPasses(rays, batch, kind, [&](std::span<const size_t> live, std::span<const Hit> hits,
                                             std::vector<uint8_t>& past) {
    for (size_t j = 0; j < live.size(); ++j) past[j] = hits[j].Valid() && visit(live[j], hits[j]);
    return Status{};
  });
}

float MicropolygonBias(const Grid* g, int i) {
  if (g && g->attributes && g->attributes->traceBias >= 0) return g->attributes->traceBias;  // Attribute "trace" "bias"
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
  WalkHits(rays, batch, RayKind::Diffuse, [&](size_t k, const Hit& h) {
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
    if (sides == Sides::Both) rays.OccludedInPlace(batch, RayKind::Diffuse);  // only Blocked() is read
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
    const RayTimes times(RaysOverShutter(rays.moving, grid), PointSeed(grid, i, 0x0cc1));
    if (samples > kRaysPerStream) {
      // A huge sample count: this point alone, in streams of kRaysPerStream.
      int blocked = 0;
      for (int k0 = 0; k0 < samples; k0 += kRaysPerStream) {
        std::vector<Ray> chunk;
        for (int k = k0; k < std::min(samples, k0 + kRaysPerStream); ++k)
          chunk.push_back(AtTime(Ray(p, sample(k, samples), bias, std::max(maxdist, bias)), times(k)));
        if (sides == Sides::Both) rays.OccludedInPlace(chunk, RayKind::Diffuse);
        else OccludedFromSide(rays, chunk, sides);
        for (const Ray& r : chunk) blocked += r.Blocked();
      }
      out[i] = float(blocked) / float(samples);
      continue;
    }
    owners.push_back({i, samples});
    for (int k = 0; k < samples; ++k)
      batch.push_back(AtTime(Ray(p, sample(k, samples), bias, std::max(maxdist, bias)), times(k)));
    if (batch.size() >= kRaysPerStream) flush();
  }
  if (!owners.empty()) flush();
  return {};
}

GatherCategory GatherCategoryOf(const sl::GatherQuery& q) {
  if (q.category == "samplepattern") return GatherCategory::SamplePattern;
  if (q.category == "environment") return GatherCategory::Environment;
  return GatherCategory::Illuminance;
}

bool GatherShadesHits(const sl::GatherQuery& q) {
  if (GatherCategoryOf(q) == GatherCategory::Environment) return true;  // its "hits" read the map
  if (ShadingHits()) return false;
  for (const sl::NamedArg& o : q.options)
    if (o.isOutput && o.out && o.name.rfind("surface:", 0) == 0) return true;
  return false;
}

namespace {

// What one gather option asks for, decided once per call rather than per ray.
enum class GatherOut { None, Direction, Origin, Length, HitP, HitN, HitColor, HitOpacity };

GatherOut GatherOutputOf(const sl::NamedArg& o) {
  if (!o.isOutput || o.type == sl::BaseType::String) return GatherOut::None;
  if (o.name == "ray:direction") return GatherOut::Direction;
  if (o.name == "ray:origin") return GatherOut::Origin;
  if (o.name == "ray:length") return GatherOut::Length;
  if (o.name == "primitive:P") return GatherOut::HitP;
  if (o.name == "primitive:N" || o.name == "primitive:Ng") return GatherOut::HitN;
  if (o.name == "surface:Ci" || o.name == "primitive:Cs") return GatherOut::HitColor;
  if (o.name == "surface:Oi" || o.name == "primitive:Os") return GatherOut::HitOpacity;
  return GatherOut::None;
}

// Whether output kind k is written on a miss too (else only where a ray hit).
bool WrittenOnMiss(GatherOut k) { return k == GatherOut::Direction || k == GatherOut::Origin; }

// The options of one gather call, read once: how its rays are made and
// which outputs each ray writes.
struct GatherSetup {
  explicit GatherSetup(const sl::GatherQuery& q)
      : maxdist(q.options, "maxdist"), bias(q.options, "bias"), samplebase(q.options, "samplebase"),
        cone(q.angle), samples(std::max(1, q.samples)), category(GatherCategoryOf(q)) {
    for (const sl::NamedArg& o : q.options) {
      outs.push_back(GatherOutputOf(o));
      if (outs.back() != GatherOut::None) asked.push_back(outs.size() - 1);
      if (outs.back() != GatherOut::None && !WrittenOnMiss(outs.back())) hitOutputs = true;
      // Only ray:direction and ray:origin need no closest hit (shBake.sl's
      // case): then an occlusion stream does.
      if (o.isOutput && outs.back() != GatherOut::Direction && outs.back() != GatherOut::Origin) needHit = true;
    }
  }
  FloatOption maxdist, bias, samplebase;
  ConeSampler::Cone cone;
  int samples;
  GatherCategory category;  // --- raykinds: only "illuminance" traces the scene
  bool cosine = true, needHit = false;
  bool hitOutputs = false;  // an output that depends on the hit (not only on the ray)
  std::vector<GatherOut> outs;  // per q.options entry
  std::vector<size_t> asked;    // the entries whose kind is not None
};

Expected<GatherSetup> MakeGatherSetup(const sl::GatherQuery& q) {
  const std::string distribution = StringOption(q.options, "distribution", "cosine");
  if (distribution != "cosine" && distribution != "uniform")
    return MakeError("gather: unknown \"distribution\" \"" + distribution + "\" (cosine or uniform)");
  GatherSetup setup(q);
  setup.cosine = distribution == "cosine";
  return setup;
}

// Writes the outputs of one traced ray: dst(j) is where option j's value
// goes. Inlined into the per-ray loops, which run it for every ray.
// Which outputs a call writes: all, only those of the ray itself
// (WrittenOnMiss: known before tracing) or only those of the hit.
enum class GatherPart { All, Ray, Hit };

template <class Dst>
[[gnu::always_inline]] inline void WriteGatherOutputs(const RayScene& rays, const sl::GatherQuery& q,
                                                      const GatherSetup& setup, const Ray& ray, const Hit& h,
                                                      bool blocked, Dst dst, GatherPart part = GatherPart::All) {
  const Vec3 d = ray.Direction();
  const Attributes* a = nullptr;
  for (const size_t j : setup.asked) {
    const GatherOut kind = setup.outs[j];
    if (!blocked && !WrittenOnMiss(kind)) continue;
    if ((part == GatherPart::Ray && !WrittenOnMiss(kind)) || (part == GatherPart::Hit && WrittenOnMiss(kind))) continue;
    float v[3] = {0, 0, 0};
    const float* from = v;
    switch (kind) {
      case GatherOut::Direction: v[0] = d.x, v[1] = d.y, v[2] = d.z; break;
      case GatherOut::Origin: v[0] = ray.orgX, v[1] = ray.orgY, v[2] = ray.orgZ; break;
      case GatherOut::Length: v[0] = h.t; break;
      case GatherOut::HitP: {
        const Vec3 p = ray.Origin() + h.t * d;
        v[0] = p.x, v[1] = p.y, v[2] = p.z;
        break;
      }
      case GatherOut::HitN: {
        Vec3 nn = UnitOr(h.ng, -d);
        if (glm::dot(nn, d) > 0) nn = -nn;  // facing the ray's origin
        v[0] = nn.x, v[1] = nn.y, v[2] = nn.z;
        break;
      }
      case GatherOut::HitColor:
      case GatherOut::HitOpacity:
        if (!a) a = rays.AttributesOf(h.geometry);
        if (!a) continue;
        from = kind == GatherOut::HitColor ? a->color : a->opacity;
        break;
      case GatherOut::None: break;
    }
    float* out = dst(j);
    const int comps = q.options[j].comps;
    if (comps == 3) {
      out[0] = from[0], out[1] = from[1], out[2] = from[2];
      continue;
    }
    for (int c = 0; c < comps; ++c) out[c] = from[std::min(c, 2)];
  }
}

// The rays of samples first .. first + count - 1 of every active point of
// q, point by point (a point's rays together, as shbake traces them), in
// streams of at most kRaysPerStream: made(i, firstSample, count, rays) sees
// each run of a point's rays before they are traced, done(i, sample, ray,
// hit, blocked) each traced ray. Buffers are the caller's, reused across calls: the rays
// are written in place (no per-ray push) and remembered as runs of one
// point's consecutive samples. Unless doneReadsRays, done reads no ray of
// an occlusion stream (only the blocked flag), whose rays are then made in
// the trace space directly (each point's origin turned once, not each
// ray's; RayScene::OccludedInTraceSpace): made(i, firstSample, count, rays,
// camera) then gets the camera-space values in `camera` (else null).
// --- gather6: the camera-space origin and directions of one run of a
// point's rays when TraceGatherRays made the rays themselves in the trace
// space (tracespace.h; its usual path for occlusion streams): the rays must
// then not be read for camera-space values.
struct CameraRays {
  Vec3 origin;
  const float *dx, *dy, *dz;
};

struct GatherStream {
  struct Run {
    int point, firstSample, count;
  };
  std::vector<Ray> rays;  // kRaysPerStream slots, the first `used` filled
  std::vector<Run> runs;
  std::vector<Hit> hits;
  std::vector<float> dx;  // one point's directions, x then y then z
  size_t used = 0;
};

template <class Made, class Done>
bool TraceGatherRays(const RayScene& rays, const Grid* grid, const sl::GatherQuery& q, const GatherSetup& setup,
                     int first, int count, GatherStream& stream, Made made, Done done, bool doneReadsRays = true) {
  bool badAxis = false;
  // --- gather6: an occlusion stream whose rays done() does not read is made in the trace space
  const bool inTraceSpace = setup.category == GatherCategory::Illuminance && !setup.needHit && !doneReadsRays;
  const TraceSpace& space = rays.space();
  const uint32_t diffuseMask = MaskOf(RayKind::Diffuse);
  stream.rays.resize(size_t(kRaysPerStream));
  stream.dx.resize(3 * size_t(kRaysPerStream));
  stream.runs.clear(), stream.used = 0;
  auto flush = [&] {
    if (stream.used == 0) return;
    const std::span<Ray> traced(stream.rays.data(), stream.used);
    if (setup.category != GatherCategory::Illuminance) {
      // --- raykinds: nothing traced: "samplepattern" rays all miss,
      // "environment" rays all reach the map (ShadeGatherHits reads it).
      const bool reached = setup.category == GatherCategory::Environment;
      size_t r = 0;
      for (const GatherStream::Run& run : stream.runs)
        for (int k = run.firstSample; k < run.firstSample + run.count; ++k, ++r) {
          done(run.point, k, stream.rays[r], Hit{}, reached);
        }
      stream.runs.clear(), stream.used = 0;
      return;
    }
    if (setup.needHit) {
      stream.hits.resize(stream.used);
      rays.Intersect(traced, stream.hits, RayKind::Diffuse);
    } else if (doneReadsRays) {
      rays.Occluded(traced, RayKind::Diffuse);
    } else {
      rays.OccludedInTraceSpace(traced);  // made there (below)
    }
    size_t r = 0;
    for (const GatherStream::Run& run : stream.runs)
      for (int k = run.firstSample; k < run.firstSample + run.count; ++k, ++r) {
        const Ray& ray = stream.rays[r];
        if (setup.needHit) done(run.point, k, ray, stream.hits[r], stream.hits[r].Valid());
        else done(run.point, k, ray, Hit{}, ray.Blocked());
      }
    stream.runs.clear(), stream.used = 0;
  };
  for (int i = 0; i < q.n; ++i) {
    if (q.mask && !q.mask[i]) continue;
    Vec3 p = ReadVec(q.P, q.pStride, i);
    const Vec3 dir = ReadVec(q.dir, q.dirStride, i);
    const bool valid = ValidAxis(dir) && IsFinite(p);
    // A NaN, infinite or zero direction (or origin): the point's rays miss.
    badAxis |= !valid;
    const float maxdist = setup.maxdist.At(i, std::numeric_limits<float>::infinity());
    const float bias = setup.bias.Given() ? setup.bias.At(i, 0) : MicropolygonBias(grid, i);
    const float far = std::max(maxdist, bias);
    const float base = setup.samplebase.At(i, 0);
    const uint64_t seed = PointSeed(grid, i, 0x6a7);
    const ConeSampler sample(valid ? glm::normalize(dir) : Vec3(0, 0, 1), setup.cone, setup.cosine, seed);
    const RayTimes times(RaysOverShutter(rays.moving, grid), seed);
    for (int k0 = first; k0 < first + count;) {
      const int take = std::min(first + count - k0, kRaysPerStream - int(stream.used));
      Ray* const chunk = stream.rays.data() + stream.used;
      Ray* r = chunk;
      CameraRays camera;
      const CameraRays* madeInTraceSpace = nullptr;
      if (!valid) {
        for (int k = 0; k < take; ++k) r[k].Set(IsFinite(p) ? p : Vec3(0), Vec3(0, 0, 1), 1.f, 0.f);
      } else if (base != 0) {
        for (int k = k0; k < k0 + take; ++k, ++r)
          r->Set(p + SampleBaseOffset(grid, i, base, seed, k), sample(k, setup.samples), bias, far);
      } else {
        float* dx = stream.dx.data();
        float* dy = dx + kRaysPerStream;
        float* dz = dy + kRaysPerStream;
        sample.Directions(k0, take, setup.samples, dx, dy, dz);
        if (inTraceSpace) {
          // The values TraceSpace::RaysFromCamera would give these rays.
          const Vec3 origin = space.FromCamera(p);
          for (int k = 0; k < take; ++k) {
            r[k].Set(origin, space.FromCamera(Vec3(dx[k], dy[k], dz[k])), bias, far);
            r[k].mask = diffuseMask;
          }
          camera = {p, dx, dy, dz};
          madeInTraceSpace = &camera;
        } else {
          for (int k = 0; k < take; ++k) r[k].Set(p, Vec3(dx[k], dy[k], dz[k]), bias, far);
        }
      }
      if (times.Moving())
        for (int k = 0; k < take; ++k) chunk[k].time = times(k0 + k);
      made(i, k0, take, chunk, madeInTraceSpace);
      if (inTraceSpace && !madeInTraceSpace) {
        const std::span<Ray> run(chunk, size_t(take));
        space.RaysFromCamera(run);
        for (Ray& ray : run) ray.mask = diffuseMask;
      }
      stream.runs.push_back({i, k0, take});
      stream.used += size_t(take);
      k0 += take;
      if (stream.used == size_t(kRaysPerStream)) flush();
    }
  }
  flush();
  return badAxis;
}

const char* const kBadGatherAxis = "gather: a NaN, infinite or zero direction or position; its rays miss";

const char* const kUnknownGatherCategory = "gather: unknown category (\"illuminance\", \"environment\", \"samplepattern\"); traced as \"illuminance\"";

bool KnownGatherCategory(const std::string& c) {
  return c.empty() || c == "illuminance" || c == "environment" || c == "samplepattern";
}

}  // namespace

Status TraceGather(const RayScene& rays, const Grid* grid, const sl::GatherQuery& q, uint8_t* hit,
                   std::vector<GatherHit>* hits, OnceWarnings* warnings) {
  auto setup = MakeGatherSetup(q);
  if (!setup) return Status(Error{setup.message()});
  if (!KnownGatherCategory(q.category)) WarnOnce(warnings, kUnknownGatherCategory);
  GatherStream stream;
  const bool badAxis = TraceGatherRays(
      rays, grid, q, *setup, q.sample, 1, stream, [](int, int, int, const Ray*, const CameraRays*) {},
      [&](int i, int, const Ray& ray, const Hit& h, bool blocked) {
        hit[i] = blocked;
        if (blocked && hits) hits->push_back({i, ray, h});
        WriteGatherOutputs(rays, q, *setup, ray, h, blocked, [&](size_t j) {
          const sl::NamedArg& o = q.options[j];
          return o.out + (o.varying ? size_t(i) * size_t(o.comps) : 0);
        });
      });
  if (badAxis) WarnOnce(warnings, kBadGatherAxis);
  return {};
}

bool GatherBatches(const sl::GatherQuery& q) { return !GatherShadesHits(q); }

Status TraceGatherBatch(const RayScene& rays, const Grid* grid, const sl::GatherQuery& q, int first, int count,
                        sl::GatherSamples& out, OnceWarnings* warnings) {
  auto setup = MakeGatherSetup(q);
  if (!setup) return Status(Error{setup.message()});
  if (!KnownGatherCategory(q.category)) WarnOnce(warnings, kUnknownGatherCategory);
  const size_t n = size_t(std::max(q.n, 0));
  out.first = first, out.count = count;
  out.hit.assign(size_t(count) * n, 0);
  out.outputs.resize(q.options.size());
  out.onMiss.resize(q.options.size());
  for (size_t j = 0; j < q.options.size(); ++j) {
    const bool asked = setup->outs[j] != GatherOut::None;
    // Only the slots of traced points are read back (the VM reads a
    // point's outputs where it is active), so stale values elsewhere are fine.
    out.outputs[j].resize(asked ? size_t(count) * n * size_t(q.options[j].comps) : 0);
    out.onMiss[j] = WrittenOnMiss(setup->outs[j]);
  }
  thread_local GatherStream stream;
  // The outputs of the ray itself (ray:direction, shBake.sl's case) are
  // written as the rays are made; after tracing, the hit flag and, only when
  // asked for, the outputs of the hit.
  const bool hitOutputs = setup->hitOutputs;
  const bool badAxis = TraceGatherRays(
      rays, grid, q, *setup, first, count, stream,
      [&](int i, int k0, int take, const Ray* made, const CameraRays* camera) __attribute__((always_inline)) {
        if (camera) {
          // --- gather6: straight from the directions made (ray:direction, a
          // triple a slot, shBake.sl's case; ray:origin the point's), one
          // output at a time rather than every output of every ray.
          for (const size_t j : setup->asked) {
            const GatherOut kind = setup->outs[j];
            if (!WrittenOnMiss(kind)) continue;
            const size_t comps = size_t(q.options[j].comps);
            float* o = out.outputs[j].data() + (size_t(k0 - first) * n + size_t(i)) * comps;
            const size_t stride = n * comps;
            if (kind == GatherOut::Direction && comps == 3) {
              for (int k = 0; k < take; ++k, o += stride)
                o[0] = camera->dx[k], o[1] = camera->dy[k], o[2] = camera->dz[k];
              continue;
            }
            for (int k = 0; k < take; ++k, o += stride) {
              const float v[3] = {kind == GatherOut::Direction ? camera->dx[k] : camera->origin.x,
                                  kind == GatherOut::Direction ? camera->dy[k] : camera->origin.y,
                                  kind == GatherOut::Direction ? camera->dz[k] : camera->origin.z};
              for (size_t c = 0; c < comps; ++c) o[c] = v[std::min<size_t>(c, 2)];
            }
          }
          return;
        }
        for (int k = k0; k < k0 + take; ++k) {
          const size_t slot = size_t(k - first) * n + size_t(i);
          WriteGatherOutputs(
              rays, q, *setup, made[k - k0], Hit{}, true,
              [&](size_t j) { return out.outputs[j].data() + slot * size_t(q.options[j].comps); }, GatherPart::Ray);
        }
      },
      [&](int i, int k, const Ray& ray, const Hit& h, bool blocked) __attribute__((always_inline)) {
        const size_t slot = size_t(k - first) * n + size_t(i);
        out.hit[slot] = blocked;
        if (!hitOutputs) return;
        WriteGatherOutputs(
            rays, q, *setup, ray, h, blocked,
            [&](size_t j) { return out.outputs[j].data() + slot * size_t(q.options[j].comps); }, GatherPart::Hit);
      },
      // Hit outputs need closest hits (an intersection stream): an occlusion
      // stream's rays are not read after tracing.
      hitOutputs);
  if (badAxis) WarnOnce(warnings, kBadGatherAxis);
  return {};
}

namespace {

// --- raykinds: gather("environment", ...)'s outputs: "environment:color",
// the "environmentmap" (any map environment() reads; an option name
// without a colon, which the shading language takes for an output) in each
// ray's direction in "environmentspace" (default "world"; black without a
// map), and "environment:direction".
Status WriteEnvironmentOutputs(const FrameShading& frame, const sl::GatherQuery& q,
                               const std::vector<GatherHit>& hits) {
  std::vector<Vec3> dirs;
  for (const GatherHit& h : hits) dirs.push_back(h.ray.Direction());
  std::vector<float> colors(dirs.size() * 3, 0.f);
  const std::string map = StringOption(q.options, "environmentmap", "");
  if (!map.empty())
    if (Status s = EnvironmentColors(frame, map, StringOption(q.options, "environmentspace", "world"), dirs, colors);
        !s.ok())
      return MakeError("gather(\"environment\"): " + s.message());
  for (const sl::NamedArg& o : q.options) {
    const bool color = o.name == "environment:color", direction = o.name == "environment:direction";
    if (!o.isOutput || !o.out || o.type == sl::BaseType::String || !(color || direction)) continue;
    for (size_t k = 0; k < hits.size(); ++k) {
      float* dst = o.out + (o.varying ? size_t(hits[k].point) * size_t(o.comps) : 0);
      const float* from = color ? &colors[k * 3] : &dirs[k].x;
      for (int c = 0; c < o.comps; ++c) dst[c] = from[std::min(c, 2)];
    }
  }
  return {};
}

}  // namespace

Status ShadeGatherHits(const RayScene& rays, const FrameShading& frame, const sl::GatherQuery& q,
                       const std::vector<GatherHit>& hits) {
  if (GatherCategoryOf(q) == GatherCategory::Environment) return WriteEnvironmentOutputs(frame, q, hits);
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
