// libFuzzer target for the mesh readers (raytrace/mesh.h): OBJ through
// tinyobjloader and PLY through Assimp, from memory. The first byte picks
// the format (even: OBJ, odd: PLY); the rest is the file. Errors are fine;
// a crash, a hang, an unbounded allocation or a mesh that breaks the
// wrapper's promises (finite vertices, indices in range, at least one
// triangle, normals one per vertex and unit or zero) is a bug.
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include "raytrace/mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const shl::MeshFormat format = (data[0] & 1) ? shl::MeshFormat::Ply : shl::MeshFormat::Obj;
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  auto mesh = shl::ParseMesh(bytes, format, "fuzz");
  if (!mesh) {
    // One printable line naming the file ("fuzz: ..." or "fuzz:LINE: ...").
    const std::string& m = mesh.message();
    if (m.rfind("fuzz:", 0) != 0) __builtin_trap();
    for (const char c : m)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) __builtin_trap();
    return 0;
  }
  if (mesh->TriangleCount() == 0 || !mesh->Validate("fuzz").ok()) __builtin_trap();
  if (mesh->normals.size() != mesh->positions.size()) __builtin_trap();
  for (const shl::Vec3& n : mesh->normals) {
    const float len2 = glm::dot(n, n);
    if (!(len2 == 0 || std::abs(len2 - 1) < 1e-3f)) __builtin_trap();
  }
  return 0;
}
