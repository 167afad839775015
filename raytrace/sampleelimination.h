// Blue-noise subsets of surface samples by weighted sample elimination
// (Yuksel 2015, "Sample Elimination for Generating Poisson Disk Sample
// Sets"): from a few times more area-uniform candidates than wanted, remove
// one at a time the candidate most crowded by its neighbours until `keep`
// remain. The survivors are spread like Poisson-disk samples, so disks of
// 1.5x the spacing radius cover the surface but for ~0.3%, where
// independent random points leave ~10% of gaps. The elimination runs tile
// by tile along a Morton curve (each tile keeps its share), so its heap
// stays in cache.
#pragma once

#include <cstdint>
#include <vector>

#include "raytrace/surfacesample.h"
#include "util/error.h"

namespace shl {

// Candidates generated per point kept (Yuksel recommends 3-5). Under disks
// of 1.5x the spacing radius, 5 leave 0.29% of a test scene uncovered, 4
// about 0.37% (independent points: 10.7%); a candidate costs 64 bytes.
inline constexpr uint64_t kCandidatesPerPoint = 5;

// Peak bytes of EliminateSamples per candidate: the candidate itself, and
// either its sort key (16) or its weight and heap slot (8), with its share
// of the cell table (at most 16, one cell per candidate).
inline constexpr uint64_t kEliminationBytesPerCandidate = sizeof(SurfaceSample) + 32;

// Keeps `keep` of `samples` (which lie on a surface of total area `area`),
// removing the others; the survivors stay in the order of a spatial grid.
// Candidates whose normals differ by more than 60 degrees do not crowd each
// other, so back-to-back sheets and a floor under a foot keep their own
// points. Deterministic, and independent of the number of threads.
Status EliminateSamples(std::vector<SurfaceSample>& samples, uint64_t keep, double area);

}  // namespace shl
