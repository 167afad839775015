#include "raytrace/mesh.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <tiny_obj_loader.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <unordered_map>

#include "raytrace/objcheck.h"
#include "raytrace/plycheck.h"
#include "util/atomicfile.h"
#include "util/filecheck.h"

namespace shl {

namespace {

bool EndsWith(const std::string& s, const char* suffix) {
  const size_t n = std::strlen(suffix);
  if (s.size() < n) return false;
  for (size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - n + i])) != suffix[i]) return false;
  return true;
}

}  // namespace

void TriangleMesh::Append(const TriangleMesh& other) {
  const bool keepNormals = (positions.empty() || normals.size() == positions.size()) &&
                           other.normals.size() == other.positions.size();
  const uint32_t base = uint32_t(positions.size());
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  if (keepNormals)
    normals.insert(normals.end(), other.normals.begin(), other.normals.end());
  else
    normals.clear();
  indices.reserve(indices.size() + other.indices.size());
  for (uint32_t i : other.indices) indices.push_back(base + i);
}

Status TriangleMesh::Validate(const std::string& name) const {
  if (indices.size() % 3 != 0) return MakeError(name + ": index count is not a multiple of 3");
  if (positions.size() >= 0xFFFFFFFFu) return MakeError(name + ": too many vertices");
  for (size_t i = 0; i < positions.size(); ++i)
    if (!IsFinite(positions[i])) return MakeError(name + ": vertex " + std::to_string(i + 1) + " is not finite");
  for (size_t i = 0; i < indices.size(); ++i)
    if (indices[i] >= positions.size())
      return MakeError(name + ": triangle " + std::to_string(i / 3 + 1) + " refers to vertex " +
                       std::to_string(indices[i] + 1) + " of " + std::to_string(positions.size()));
  if (!normals.empty() && normals.size() != positions.size())
    return MakeError(name + ": " + std::to_string(normals.size()) + " normals for " +
                     std::to_string(positions.size()) + " vertices");
  for (size_t i = 0; i < normals.size(); ++i)
    if (!IsFinite(normals[i])) return MakeError(name + ": vertex " + std::to_string(i + 1) + ": normal is not finite");
  return {};
}

namespace {

// PLY (ASCII and binary) through Assimp, the kept library Debian packages
// for it. Every mesh of the file is merged; node transforms are applied.
Expected<TriangleMesh> ParsePly(std::string_view bytes, const std::string& path) {
  Assimp::Importer importer;
  // Keep only what a scene of occluders needs.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_COLORS | aiComponent_TEXCOORDS |
                                                          aiComponent_MATERIALS | aiComponent_TEXTURES);
  // Assimp's PLY importer crashes on malformed files; only bytes whose
  // header and item sizes are consistent and whose face indices are in
  // range reach it (this also keeps Assimp's other importers out).
  if (Status s = CheckPly(bytes, path); !s) return s;
  const aiScene* scene = importer.ReadFileFromMemory(
      bytes.data(), bytes.size(),
      aiProcess_Triangulate | aiProcess_PreTransformVertices | aiProcess_RemoveComponent | aiProcess_SortByPType |
          aiProcess_FindDegenerates,
      "ply");
  if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || !scene->mRootNode) {
    std::string err = OneLine(importer.GetErrorString());
    if (err.empty()) err = "cannot parse";
    return MakeError(path + ": " + err);
  }
  TriangleMesh mesh;
  bool allHaveNormals = true;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* src = scene->mMeshes[m];
    if (!(src->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;  // points, lines
    const uint32_t base = uint32_t(mesh.positions.size());
    for (unsigned v = 0; v < src->mNumVertices; ++v) {
      const aiVector3D& p = src->mVertices[v];
      mesh.positions.push_back({p.x, p.y, p.z});
      if (src->HasNormals()) {
        const aiVector3D& n = src->mNormals[v];
        mesh.normals.push_back({n.x, n.y, n.z});
      }
    }
    allHaveNormals = allHaveNormals && src->HasNormals();
    for (unsigned f = 0; f < src->mNumFaces; ++f) {
      const aiFace& face = src->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k) mesh.indices.push_back(base + face.mIndices[k]);
    }
  }
  if (mesh.indices.empty()) return MakeError(path + ": no triangles");
  if (!allHaveNormals) mesh.normals.clear();
  if (Status s = mesh.Validate(path); !s) return s;
  // Normals from the file are used only if all are usable unit vectors.
  bool usable = !mesh.normals.empty();
  for (Vec3& n : mesh.normals) {
    const float len = glm::length(n);
    if (!(len > 1e-20f) || !std::isfinite(len)) {
      usable = false;
      break;
    }
    n /= len;
    if (std::abs(glm::dot(n, n) - 1) > 1e-4f) {  // denormal input: imprecise
      usable = false;
      break;
    }
  }
  if (!usable) ComputeVertexNormals(mesh);
  return mesh;
}

}  // namespace

Expected<TriangleMesh> LoadMesh(const std::string& path) {
  if (Status s = CheckRegularFile(path); !s) return Error{s.message()};  // read whole
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(path + ": cannot open: " + std::strerror(errno));
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return MakeError(path + ": read failed");
  return ParseMesh(bytes, EndsWith(path, ".ply") ? MeshFormat::Ply : MeshFormat::Obj, path);
}

Expected<TriangleMesh> ParseMesh(std::string_view bytes, MeshFormat format, const std::string& path) {
  if (format == MeshFormat::Ply) return ParsePly(bytes, path);
  if (Status s = CheckObjNumbers(bytes, path); !s) return s;
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  // Materials are not needed (no mtl text is given; a mtllib line only warns).
  if (!reader.ParseFromString(std::string(bytes), std::string(), config) || !reader.Error().empty()) {
    std::string err = OneLine(reader.Error());
    if (err.empty()) err = "cannot parse";
    return MakeError(path + ": " + err);
  }
  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  TriangleMesh mesh;
  const size_t nv = attrib.vertices.size() / 3;
  mesh.positions.resize(nv);
  for (size_t i = 0; i < nv; ++i)
    mesh.positions[i] = {attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]};
  const size_t nn = attrib.normals.size() / 3;
  std::vector<Vec3> accumulated(nv, Vec3(0.0f));
  bool allCornersHaveNormals = nn > 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    size_t offset = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
      const size_t corners = shape.mesh.num_face_vertices[f];
      if (corners != 3) {
        // Triangulation leaves only degenerate faces (points, lines): skip them.
        offset += corners;
        continue;
      }
      for (size_t k = 0; k < 3; ++k) {
        const tinyobj::index_t& idx = shape.mesh.indices[offset + k];
        if (idx.vertex_index < 0 || size_t(idx.vertex_index) >= nv)
          return MakeError(path + ": shape '" + PrintableText(shape.name) + "' face " + std::to_string(f + 1) +
                           " refers to vertex " + std::to_string(idx.vertex_index + 1) + " of " +
                           std::to_string(nv));
        mesh.indices.push_back(uint32_t(idx.vertex_index));
        if (idx.normal_index < 0 || size_t(idx.normal_index) >= nn) {
          allCornersHaveNormals = false;
        } else {
          const size_t n = size_t(idx.normal_index);
          accumulated[idx.vertex_index] +=
              Vec3(attrib.normals[3 * n], attrib.normals[3 * n + 1], attrib.normals[3 * n + 2]);
        }
      }
      offset += 3;
    }
  }
  if (mesh.indices.empty()) return MakeError(path + ": no triangles");
  if (Status s = mesh.Validate(path); !s) return s;
  bool usable = allCornersHaveNormals;
  if (usable) {
    for (Vec3& n : accumulated) {
      const float len = glm::length(n);
      if (!(len > 1e-20f) || !std::isfinite(len)) {
        usable = false;
        break;
      }
      n /= len;
      if (std::abs(glm::dot(n, n) - 1) > 1e-4f) {
        usable = false;
        break;
      }
    }
  }
  if (usable)
    mesh.normals = std::move(accumulated);
  else
    ComputeVertexNormals(mesh);
  return mesh;
}

Status WriteObj(const TriangleMesh& mesh, const std::string& path) {
  if (Status s = mesh.Validate(path); !s) return s;
  AtomicFile file;
  if (Status s = file.Open(path); !s) return s;
  FILE* f = file.Stream();
  std::fprintf(f, "# shlight mesh: %zu vertices, %zu triangles\n", mesh.positions.size(), mesh.TriangleCount());
  for (const Vec3& p : mesh.positions) std::fprintf(f, "v %.9g %.9g %.9g\n", p.x, p.y, p.z);
  const bool normals = mesh.normals.size() == mesh.positions.size();
  if (normals)
    for (const Vec3& n : mesh.normals) std::fprintf(f, "vn %.7g %.7g %.7g\n", n.x, n.y, n.z);
  for (size_t t = 0; t < mesh.TriangleCount(); ++t) {
    const uint32_t a = mesh.indices[3 * t] + 1, b = mesh.indices[3 * t + 1] + 1, c = mesh.indices[3 * t + 2] + 1;
    if (normals)
      std::fprintf(f, "f %u//%u %u//%u %u//%u\n", a, a, b, b, c, c);
    else
      std::fprintf(f, "f %u %u %u\n", a, b, c);
  }
  if (std::ferror(f)) return MakeError(path + ": write failed");
  return file.Commit();
}

void ComputeVertexNormals(TriangleMesh& mesh) {
  std::vector<Vec3> n(mesh.positions.size(), Vec3(0.0f));
  for (size_t t = 0; t < mesh.TriangleCount(); ++t) {
    const uint32_t a = mesh.indices[3 * t], b = mesh.indices[3 * t + 1], c = mesh.indices[3 * t + 2];
    // The cross product's length is twice the area: area weighting for free.
    const Vec3 fn = glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
    n[a] += fn, n[b] += fn, n[c] += fn;
  }
  bool ok = true;
  for (Vec3& v : n) {
    const float len = glm::length(v);
    v = len > 0 ? v / len : Vec3(0.0f);  // unreferenced or degenerate-only vertices
    const float len2 = glm::dot(v, v);
    ok = ok && (len2 == 0 || std::abs(len2 - 1) < 1e-4f);
  }
  if (!ok) {
    // Coordinates near the float range overflow the products, tiny ones
    // underflow: redo in double (rare, so ordinary meshes keep the float
    // results bit for bit).
    std::vector<DVec3> d(mesh.positions.size(), DVec3(0.0));
    for (size_t t = 0; t < mesh.TriangleCount(); ++t) {
      const uint32_t a = mesh.indices[3 * t], b = mesh.indices[3 * t + 1], c = mesh.indices[3 * t + 2];
      const DVec3 pa(mesh.positions[a]);
      const DVec3 fn = glm::cross(DVec3(mesh.positions[b]) - pa, DVec3(mesh.positions[c]) - pa);
      d[a] += fn, d[b] += fn, d[c] += fn;
    }
    for (size_t i = 0; i < n.size(); ++i) {
      const double len = glm::length(d[i]);
      n[i] = len > 0 && std::isfinite(len) ? Vec3(d[i] / len) : Vec3(0.0f);
    }
  }
  mesh.normals = std::move(n);
}

TriangleMesh Subdivide(const TriangleMesh& input, int levels) {
  TriangleMesh mesh = input;
  const bool normals = mesh.normals.size() == mesh.positions.size();
  for (int level = 0; level < levels; ++level) {
    TriangleMesh next;
    next.positions = mesh.positions;
    if (normals) next.normals = mesh.normals;
    next.indices.reserve(mesh.indices.size() * 4);
    std::unordered_map<uint64_t, uint32_t> midpoints;
    midpoints.reserve(mesh.indices.size());
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const uint64_t key = a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a);
      auto [it, inserted] = midpoints.try_emplace(key, uint32_t(next.positions.size()));
      if (inserted) {
        next.positions.push_back(0.5f * (mesh.positions[a] + mesh.positions[b]));
        if (normals) {
          const Vec3 n = mesh.normals[a] + mesh.normals[b];
          const float len = glm::length(n);
          next.normals.push_back(len > 0 ? n / len : mesh.normals[a]);
        }
      }
      return it->second;
    };
    for (size_t t = 0; t < mesh.TriangleCount(); ++t) {
      const uint32_t a = mesh.indices[3 * t], b = mesh.indices[3 * t + 1], c = mesh.indices[3 * t + 2];
      const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      for (uint32_t i : {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca}) next.indices.push_back(i);
    }
    mesh = std::move(next);
  }
  return mesh;
}

TriangleMesh GroundPlane(const Vec3& c, float h) {
  TriangleMesh m;
  m.positions = {{c.x - h, c.y, c.z - h}, {c.x + h, c.y, c.z - h}, {c.x + h, c.y, c.z + h}, {c.x - h, c.y, c.z + h}};
  m.normals.assign(4, Vec3(0, 1, 0));
  // Counter-clockwise seen from +y, so the face normal is +y.
  m.indices = {0, 2, 1, 0, 3, 2};
  return m;
}

}  // namespace shl
