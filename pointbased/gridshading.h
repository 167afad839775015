// Point-based lookups over a diced grid, most of them interpolated: the
// light a grid's points see from the baked disks changes slowly from one
// micropolygon to the next (the lookups' raster is a few degrees per pixel
// and the disks are the size of a micropolygon), so a lookup at every other
// vertex in u and v carries the grid, and the points between them take the
// mean of their two or four neighbours wherever those agree. Where they do
// not (a contact shadow, a corner, a disk edge passing between them) the
// points between are looked up as well.
#pragma once

#include <cstdint>

#include "pointbased/pointbased.h"

namespace shl::pointbased {

// The points of an nu x nv grid (index j * nu + i), out[k] for P[k], N[k]
// where active[k] (null: all): an exact lookup (PointBasedShader::ShadeMany,
// all of a pass together) at each vertex with even i or i = nu - 1 and even
// j or j = nv - 1, the rest the mean of the two or four such vertices around
// them when those are active and their occlusion and each colour channel lie
// within maxVariation of each other, else looked up too. maxVariation <= 0
// (or a grid too small to leave points between) looks up every point.
// Returns the number of points looked up.
size_t ShadeGrid(PointBasedShader& shader, const SurfelTree& tree, const Vec3* P, const Vec3* N,
                 const uint8_t* active, int nu, int nv, float maxVariation, PointBasedResult* out);

}  // namespace shl::pointbased
