// Shading at ray hits: the hit objects' own surface shaders (with their
// lights) run on grids of hit points, for gather()'s "surface:..." outputs,
// trace() and indirectdiffuse().
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "renderer/reyes/channels.h"
#include "renderer/reyes/raytracing.h"
#include "renderer/reyes/shading.h"
#include "util/error.h"

namespace shl::reyes {

// What the surface shaders gave at each hit: Ci and Oi (3 floats per hit)
// and the output variables of `outputs` (outputs.comps floats per hit; a
// variable the shader or hit lacks is 0).
struct HitShading {
  AovLayout outputs;
  // --- lights: set by the caller that reads Oi alone (ShadeGrid's opacityOnly)
  bool opacityOnly = false;
  std::vector<float> Ci, Oi, values;
};

// True while this thread shades hits: a tracing call made by a shader run
// at a hit is not shaded again (the hit keeps its object's Color/Opacity).
bool ShadingHits();

// Shades every valid hit of `hits`, one row grid per geometry (object
// attributes): P the hit, N = Ng the triangle's normal facing the ray, I the
// ray's direction, Cs/Os the object's Color/Opacity; s, t, u, v, dPdu and
// dPdv the hit object's own, interpolated from its triangle's vertices
// (RayScene::HitParameters; 0 when the scene keeps none); du, dv 0; no
// displacement shader (RayScene::HitAttributesOf). seed
// varies the shaders' random() between calls. Inside
// ShadingHits(), Ci/Oi are the objects' Color/Opacity and the values 0.
Status ShadeHits(const RayScene& rays, const FrameShading& frame, std::span<const GatherHit> hits, uint64_t seed,
                 HitShading& out);

}  // namespace shl::reyes
