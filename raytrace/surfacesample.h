// Point samples spread evenly over a triangle mesh, for point clouds made
// from meshes (meshtoptc) and for benchmarks.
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

// How SampleSurface places its points.
enum class SurfacePlacement {
  // Blue noise: spread like Poisson-disk samples, by weighted sample
  // elimination from kCandidatesPerPoint x `count` area-uniform candidates
  // (raytrace/sampleelimination.h). Disks of the default radius leave no
  // measurable gap.
  kBlueNoise,
  // Independently at random, uniform over the area: disks of radius r cover
  // all but exp(-n pi r^2 / A) of the surface (10.5% for overlap 1.5).
  kIndependent,
};

// `count` samples with unit normals. Each triangle's share is proportional
// to its area. The radius is sqrt(A / (pi n)) * overlap, where A is the
// total area and n the count: the radius of a disk with the area per point,
// times the overlap, so with blue-noise placement the disks of overlap 1.5
// cover the surface without gaps. Deterministic for a given seed and
// independent of the number of threads.
Expected<std::vector<SurfaceSample>> SampleSurface(const TriangleMesh& mesh, uint64_t count, uint64_t seed,
                                                   float overlap = 1.5f,
                                                   SurfacePlacement placement = SurfacePlacement::kBlueNoise);

// Peak bytes SampleSurface and MortonSort need for `count` samples, besides
// the mesh: what a caller checks against the memory it has before asking.
uint64_t SampleSurfaceBytes(uint64_t count, SurfacePlacement placement = SurfacePlacement::kBlueNoise);

// Total surface area.
double SurfaceArea(const TriangleMesh& mesh);

// Sorts samples along a Morton (Z-order) curve of their positions in the
// bounding box, 21 bits per axis, so neighbours in the file are neighbours in
// space (better cache use and ray coherence in the bake).
void MortonSort(std::vector<SurfaceSample>& samples);
uint64_t MortonCode(const Vec3& p, const Vec3& lo, const Vec3& hi);

}  // namespace shl
