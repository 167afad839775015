// Reproducible refinement of a triangle mesh to a given triangle count, and a
// procedural displacement: the examples' meshes of the thesis' sizes (table
// 6.1: ~36k, ~350k, ~870k, ~1.09M triangles) made from the Stanford bunny.
//
// RefineToCount splits the longest edge until the mesh has `triangles`
// triangles. Splitting an edge splits every triangle on it (two inside the
// mesh, one on a boundary), so the mesh stays watertight where it was: no
// T-junctions, no cracks once displaced. The new vertex lies on the cubic
// edge curve of PN triangles (Vlachos et al. 2001) through the end points
// and their normals, so the refined surface is smooth rather than the
// original facets. Ties in length are broken by vertex indices: the result
// depends only on the input, bit for bit (single-threaded, no hashing order).
#pragma once

#include <cstddef>
#include <cstdint>

#include "raytrace/mesh.h"
#include "util/error.h"

namespace shl {

// Refines to exactly `triangles` triangles; a closed mesh (no boundary edge)
// only grows by two, so an odd difference ends one triangle short. Input
// normals are used when present (else computed); the output has normals
// interpolated along the same curves. Fails when triangles is below the
// input's count or the mesh has an edge shared by more than two triangles.
Expected<TriangleMesh> RefineToCount(const TriangleMesh& mesh, size_t triangles);

struct DisplaceOptions {
  float amplitude = 0;   // world units, the noise's peak displacement
  float frequency = 1;   // noise features per world unit
  int octaves = 3;       // each twice the frequency and half the amplitude
  uint64_t seed = 1;
};

// Moves every vertex along its normal by a value-noise function of its
// position (deterministic: a hash of the lattice point and the seed), then
// recomputes the vertex normals from the faces.
void DisplaceAlongNormals(TriangleMesh& mesh, const DisplaceOptions& options);

// The noise itself, in [-1, 1] (sum of octaves normalised by their weights).
float DisplacementNoise(const Vec3& p, const DisplaceOptions& options);

}  // namespace shl
