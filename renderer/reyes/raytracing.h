// Ray tracing inside shrender: the shading functions that trace through the
// frame's ray scene (rayscene.h): occlusion(), gather().
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "renderer/reyes/rayscene.h"
#include "renderer/sl/vm.h"
#include "util/error.h"

namespace shl::reyes {

// Per-point default ray bias from the micropolygon size (half the diagonal
// of the grid's micropolygons); 0 when the points are not a grid.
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
// to *hits when "surface:Ci"/"surface:Oi" are asked for (null: not kept).
Status TraceGather(const RayScene& rays, const Grid* grid, const sl::GatherQuery& q, uint8_t* hit,
                   std::vector<GatherHit>* hits = nullptr);

// True when q asks for an output of the hit's surface shader.
bool GatherShadesHits(const sl::GatherQuery& q);

// Runs the hit objects' surface shaders (with their lights) on grids of the
// hit points, one grid per attribute set, and writes their Ci and Oi to
// q's "surface:Ci" and "surface:Oi" outputs. Hits found while shading a hit
// are not shaded again (they keep the hit object's Color and Opacity).
Status ShadeGatherHits(const RayScene& rays, const struct FrameShading& frame, const sl::GatherQuery& q,
                       const std::vector<GatherHit>& hits);

}  // namespace shl::reyes
