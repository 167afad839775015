// Ray tracing inside shrender: the shading functions that trace through the
// frame's ray scene (rayscene.h): occlusion(), gather().
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "renderer/reyes/rayscene.h"
#include "renderer/sl/vm.h"
#include "util/error.h"

namespace shl::reyes {

class OnceWarnings;

// --- trace: walks each ray of batch through the surfaces it crosses,
// closest hits first, traced as streams over all rays still walking:
// visit(k, hit) sees ray k's next hit and returns true to step past it (at
// most 64 hits per ray). Counts batch's rays in raysTraced. The rays are of
// one kind (they see only the objects visible to it).
void WalkHits(const RayScene& rays, std::span<const Ray> batch, RayKind kind,
              const std::function<bool(size_t, const Hit&)>& visit);
// --- raykinds: the same a pass at a time: visit(live, hits, stepPast) sees
// the closest hit hits[j] of every ray batch[live[j]] still walking (some
// invalid: those rays are done) and sets stepPast[j] to walk on past it.
using HitPassVisitor =
    std::function<Status(std::span<const size_t> live, std::span<const Hit> hits, std::vector<uint8_t>& stepPast)>;
Status WalkHitPasses(const RayScene& rays, std::span<const Ray> batch, RayKind kind, const HitPassVisitor& visit);

// Per-point default ray bias: the shading object's `Attribute "trace"
// "bias"` when given (--- raykinds), else half the diagonal of the grid's
// micropolygon at the point (1e-4 when the points are not a grid).
float MicropolygonBias(const Grid* grid, int i);

// occlusion(P, N, samples, ...): the occluded fraction of the cosine-weighted
// cone around N for each active point. Options "maxdist", "coneangle",
// "bias", "hitsides" ("both", "front", "back").
Status TraceOcclusion(const RayScene& rays, const Grid* grid, int n, const uint8_t* mask,
                      const std::vector<sl::NamedArg>& args, const std::vector<sl::NamedArg>& options, float* out);

// One gather() ray that hit: the shading point, the ray and the hit.
struct GatherHit {
  int point = 0;
  Ray ray;
  Hit hit;
};

// One sample of gather(): see docs/render.md for the outputs. The hits go
// to *hits when "surface:..." outputs are asked for (null: not kept). Bad
// directions are reported once through warnings (null: not reported).
Status TraceGather(const RayScene& rays, const Grid* grid, const sl::GatherQuery& q, uint8_t* hit,
                   std::vector<GatherHit>* hits = nullptr, OnceWarnings* warnings = nullptr);

// gather() loops traced in batches (ShadingHost::GatherBatch): all but
// those whose hits are shaded (their shaders run per sample).
bool GatherBatches(const sl::GatherQuery& q);

// Samples first .. first + count - 1 of the gather loop q for every active
// point, each point's rays traced together; hit flags and outputs into out
// (sl::GatherSamples). The same rays and values as TraceGather per sample.
Status TraceGatherBatch(const RayScene& rays, const Grid* grid, const sl::GatherQuery& q, int first, int count,
                        sl::GatherSamples& out, OnceWarnings* warnings = nullptr);

// --- raykinds: what a gather loop's category asks for: "illuminance" (or
// "", or an unknown name, with one warning) traces the objects visible to
// diffuse rays; "samplepattern" traces nothing, every sample a miss (its
// "ray:direction"/"ray:origin" only); "environment" traces nothing, every
// sample reaching the map of its "environmentmap" option.
enum class GatherCategory { Illuminance, SamplePattern, Environment };
GatherCategory GatherCategoryOf(const sl::GatherQuery& q);

// True when q asks for an output of the hit's surface shader ("surface:...")
// and this thread is not already shading hits, or q's category is
// "environment" (its outputs are written after tracing, ShadeGatherHits).
bool GatherShadesHits(const sl::GatherQuery& q);

// Runs the hit objects' surface shaders (with their lights) on grids of the
// hit points, one grid per attribute set (hitshading.h), and writes q's
// "surface:Ci", "surface:Oi" and "surface:name" outputs (the shader's
// output variable or global of that name; 0 where it has none). Hits found
// while shading a hit are not shaded again (they keep the hit object's
// Color and Opacity).
Status ShadeGatherHits(const RayScene& rays, const struct FrameShading& frame, const sl::GatherQuery& q,
                       const std::vector<GatherHit>& hits);

}  // namespace shl::reyes
