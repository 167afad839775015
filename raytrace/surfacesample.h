// Area-uniform point samples on a triangle mesh, for point clouds made from
// meshes (meshtoptc) and for benchmarks.
#pragma once

#include <cstdint>
#include <vector>

#include "raytrace/mesh.h"
#include "util/error.h"
#include "util/math.h"

namespace shl {

struct SurfaceSample {
  Vec3 position;
  Vec3 normal;     // interpolated vertex normal (unit), or the face normal
  float radius;    // disk radius covering the local spacing
  uint32_t triangle;
};

// `count` samples, each triangle receiving a number proportional to its area
// (stratified: the expected count rounded by a running remainder, so the
// total is exact). Positions are uniform inside each triangle. The radius is
// sqrt(A / (pi n)) * overlap, where A is the total area and n the count, so
// the disks cover the surface about `overlap^2` times (1.5 -> no gaps).
// Deterministic for a given seed.
Expected<std::vector<SurfaceSample>> SampleSurface(const TriangleMesh& mesh, uint64_t count,
                                                   uint64_t seed, float overlap = 1.5f);

// Total surface area.
double SurfaceArea(const TriangleMesh& mesh);

// Sorts samples along a Morton (Z-order) curve of their positions in the
// bounding box, 21 bits per axis, so neighbours in the file are neighbours in
// space (better cache use and ray coherence in the bake).
void MortonSort(std::vector<SurfaceSample>& samples);
uint64_t MortonCode(const Vec3& p, const Vec3& lo, const Vec3& hi);

}  // namespace shl
