// Culling a grid before it is shaded or sampled: one-sided micropolygons
// facing away from the eye, and the per-object switches of
// `Attribute "cull" "hidden"` / `"backfacing"` (attributes.h).
#pragma once

#include "renderer/reyes/grid.h"

namespace shl::reyes {

// True when grid point i's geometric normal points away from the eye (along I).
inline bool FacesAway(const Grid& g, int i) {
  const float* ng = &g.Ng[size_t(i) * 3];
  const float* in = &g.I[size_t(i) * 3];
  return ng[0] * in[0] + ng[1] * in[1] + ng[2] * in[2] > 0;
}

// True when a one-sided grid need not be shaded at all: every point faces
// away (so the hider samples none of its micropolygons), it does not move
// (another time might turn it round) and no displacement shader can turn it
// round, and its attributes let backfacing geometry be culled.
bool CullBackfacingGrid(const Grid& g);

}  // namespace shl::reyes
