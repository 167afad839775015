// Triangle meshes: loading from files, vertex normals, subdivision.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "util/error.h"
#include "util/math.h"

namespace shl {

struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;       // one per position, or empty
  std::vector<uint32_t> indices;   // three per triangle, into positions

  size_t TriangleCount() const { return indices.size() / 3; }
  // Appends another mesh (its indices shifted). Normals are kept only if both
  // meshes have them.
  void Append(const TriangleMesh& other);
  // Finite positions, indices in range, normals (if any) finite and one per
  // position.
  // Errors name `name` and the offending vertex or triangle.
  Status Validate(const std::string& name) const;
};

// Reads a Wavefront OBJ (polygons are triangulated; several objects/groups
// are merged). Per-vertex normals are taken from the file when every
// face corner refers to one, else computed from the faces (area weighted).
// Files ending in .ply (ASCII or binary PLY) are read through Assimp, with
// the normals of the file when every vertex has one.
// Errors are one line naming the file: unreadable, unparsable, no
// triangles, non-finite vertices or normals (OBJ: file:line, numbers that
// are not numbers too; see objcheck.h), out-of-range indices.
Expected<TriangleMesh> LoadMesh(const std::string& path);

enum class MeshFormat { Obj, Ply };
// The same from bytes in memory (name is used in errors); LoadMesh reads the
// file and calls this. The fuzz target's entry point.
Expected<TriangleMesh> ParseMesh(std::string_view bytes, MeshFormat format, const std::string& name);

// Writes an OBJ (positions, normals if present, faces), atomically.
Status WriteObj(const TriangleMesh& mesh, const std::string& path);

// Area-weighted vertex normals from the faces (replaces mesh.normals).
void ComputeVertexNormals(TriangleMesh& mesh);

// Splits every triangle into four at its edge midpoints, `levels` times
// (shared edges get one new vertex). Normals are interpolated and normalized.
TriangleMesh Subdivide(const TriangleMesh& mesh, int levels);

// A square ground plane of two triangles at height y, facing +y.
TriangleMesh GroundPlane(const Vec3& center, float halfSize);

}  // namespace shl
