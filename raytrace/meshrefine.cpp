#include "raytrace/meshrefine.h"

#include <cmath>
#include <queue>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "util/random.h"

namespace shl {

namespace {

constexpr uint32_t kNoTriangle = 0xFFFFFFFFu;

uint64_t EdgeKey(uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a); }

// The (at most two) triangles on an edge.
struct EdgeFaces {
  uint32_t face[2] = {kNoTriangle, kNoTriangle};
  bool Boundary() const { return face[1] == kNoTriangle; }
};

// An edge waiting to be split: longest first, then by vertex indices, so
// the order never depends on anything but the mesh.
struct Candidate {
  float lengthSquared;
  uint32_t a, b;  // a < b
  bool operator<(const Candidate& o) const {
    return std::tie(lengthSquared, o.a, o.b) < std::tie(o.lengthSquared, a, b);
  }
};

class Refiner {
 public:
  explicit Refiner(TriangleMesh mesh) : mesh_(std::move(mesh)) {}

  Status Build() {
    if (mesh_.normals.size() != mesh_.positions.size()) ComputeVertexNormals(mesh_);
    const size_t n = mesh_.TriangleCount();
    edges_.reserve(n * 3);
    for (size_t t = 0; t < n; ++t)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = mesh_.indices[3 * t + k], b = mesh_.indices[3 * t + (k + 1) % 3];
        if (a == b) continue;  // a degenerate corner: nothing to split there
        auto [it, inserted] = edges_.try_emplace(EdgeKey(a, b));
        if (inserted) {
          it->second.face[0] = uint32_t(t);
          Push(a, b);
        } else if (it->second.face[1] == kNoTriangle && it->second.face[0] != t) {
          it->second.face[1] = uint32_t(t);
        } else if (it->second.face[0] != t) {
          return MakeError("edge " + std::to_string(a) + "-" + std::to_string(b) +
                           " is shared by more than two triangles (not a manifold mesh)");
        }
      }
    return {};
  }

  // Splits until `target` triangles (or one short on a closed mesh).
  void Run(size_t target) {
    size_t count = mesh_.TriangleCount();
    while (count < target && !heap_.empty()) {
      const Candidate c = heap_.top();
      heap_.pop();
      auto it = edges_.find(EdgeKey(c.a, c.b));
      if (it == edges_.end()) continue;  // split already
      // One triangle to go: only a boundary edge adds exactly one.
      if (count + 1 == target && !it->second.Boundary()) continue;
      count += Split(c.a, c.b, it->second);
    }
  }

  TriangleMesh Take() { return std::move(mesh_); }

 private:
  void Push(uint32_t a, uint32_t b) {
    if (a > b) std::swap(a, b);
    const Vec3 d = mesh_.positions[b] - mesh_.positions[a];
    heap_.push({glm::dot(d, d), a, b});
  }

  // The midpoint of the PN-triangle edge curve from a to b:
  // (a + b)/2 - ((b-a).na na + (a-b).nb nb) / 8.
  uint32_t NewVertex(uint32_t a, uint32_t b) {
    const Vec3 pa = mesh_.positions[a], pb = mesh_.positions[b];
    const Vec3 na = mesh_.normals[a], nb = mesh_.normals[b];
    const Vec3 p = 0.5f * (pa + pb) - (glm::dot(pb - pa, na) * na + glm::dot(pa - pb, nb) * nb) * 0.125f;
    Vec3 n = na + nb;
    const float len = glm::length(n);
    n = len > 0 ? n / len : na;
    mesh_.positions.push_back(p);
    mesh_.normals.push_back(n);
    return uint32_t(mesh_.positions.size() - 1);
  }

  void Replace(uint32_t a, uint32_t b, uint32_t from, uint32_t to) {
    EdgeFaces& e = edges_[EdgeKey(a, b)];
    for (uint32_t& f : e.face)
      if (f == from) {
        f = to;
        return;
      }
  }
  void Add(uint32_t a, uint32_t b, uint32_t face) {
    EdgeFaces& e = edges_[EdgeKey(a, b)];
    (e.face[0] == kNoTriangle ? e.face[0] : e.face[1]) = face;
  }

  // Splits edge a-b and its triangles at a new vertex m; returns how many
  // triangles were added.
  size_t Split(uint32_t a, uint32_t b, EdgeFaces faces) {
    edges_.erase(EdgeKey(a, b));
    const uint32_t m = NewVertex(a, b);
    size_t added = 0;
    for (uint32_t t : faces.face) {
      if (t == kNoTriangle) continue;
      uint32_t* tri = &mesh_.indices[3 * size_t(t)];
      int k = 0;
      while (!((tri[k] == a && tri[(k + 1) % 3] == b) || (tri[k] == b && tri[(k + 1) % 3] == a))) ++k;
      const uint32_t u = tri[k], v = tri[(k + 1) % 3], w = tri[(k + 2) % 3];
      // t keeps (u, m, w); the new triangle is (m, v, w): both keep t's winding.
      const uint32_t added_face = uint32_t(mesh_.TriangleCount());
      tri[(k + 1) % 3] = m;
      for (uint32_t i : {m, v, w}) mesh_.indices.push_back(i);
      Replace(v, w, t, added_face);
      Add(u, m, t);
      Add(m, v, added_face);
      Add(m, w, t);
      Add(m, w, added_face);
      Push(u, m);
      Push(m, v);
      Push(m, w);
      ++added;
    }
    return added;
  }

  TriangleMesh mesh_;
  std::unordered_map<uint64_t, EdgeFaces> edges_;
  std::priority_queue<Candidate> heap_;
};

// A value in [-1, 1] per lattice point: the point's coordinates hashed
// into the seed one after another.
float LatticeValue(int64_t x, int64_t y, int64_t z, uint64_t seed) {
  uint64_t h = seed;
  for (int64_t c : {x, y, z}) h = SplitMix64{h ^ uint64_t(c)}.Next();
  return float(SplitMix64{h}.Uniform() * 2 - 1);
}

float ValueNoise(const Vec3& p, uint64_t seed) {
  const Vec3 f = glm::floor(p);
  const Vec3 t = p - f;
  const Vec3 s = t * t * (3.0f - 2.0f * t);  // smoothstep: no creases at cell faces
  const int64_t x = int64_t(f.x), y = int64_t(f.y), z = int64_t(f.z);
  float c[2][2][2];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) c[i][j][k] = LatticeValue(x + i, y + j, z + k, seed);
  auto lerp = [](float a, float b, float w) { return a + (b - a) * w; };
  const float x00 = lerp(c[0][0][0], c[1][0][0], s.x), x10 = lerp(c[0][1][0], c[1][1][0], s.x);
  const float x01 = lerp(c[0][0][1], c[1][0][1], s.x), x11 = lerp(c[0][1][1], c[1][1][1], s.x);
  return lerp(lerp(x00, x10, s.y), lerp(x01, x11, s.y), s.z);
}

}  // namespace

Expected<TriangleMesh> RefineToCount(const TriangleMesh& mesh, size_t triangles) {
  if (triangles < mesh.TriangleCount())
    return MakeError("cannot refine " + std::to_string(mesh.TriangleCount()) + " triangles down to " +
                     std::to_string(triangles));
  Refiner r(mesh);
  if (Status s = r.Build(); !s) return MakeError(s.message());
  r.Run(triangles);
  return r.Take();
}

float DisplacementNoise(const Vec3& p, const DisplaceOptions& o) {
  float sum = 0, weight = 0, amp = 1, freq = o.frequency;
  for (int i = 0; i < o.octaves; ++i) {
    sum += amp * ValueNoise(p * freq, o.seed + uint64_t(i));
    weight += amp;
    amp *= 0.5f, freq *= 2;
  }
  return weight > 0 ? sum / weight : 0;
}

void DisplaceAlongNormals(TriangleMesh& mesh, const DisplaceOptions& o) {
  if (mesh.normals.size() != mesh.positions.size()) ComputeVertexNormals(mesh);
  if (o.amplitude != 0)
    for (size_t i = 0; i < mesh.positions.size(); ++i)
      mesh.positions[i] += mesh.normals[i] * (o.amplitude * DisplacementNoise(mesh.positions[i], o));
  ComputeVertexNormals(mesh);
}

}  // namespace shl
