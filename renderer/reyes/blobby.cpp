#include "renderer/reyes/blobby.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "renderer/reyes/polygon.h"
#include "util/parallel.h"

namespace shl::reyes {
namespace {

// (1 - r2)^3 inside the unit distance, 0 beyond.
double Falloff(double r2) {
  if (r2 >= 1) return 0;
  const double a = 1 - r2;
  return a * a * a;
}

Xform MatrixAt(ri::Floats f, size_t at) {
  Xform m;
  for (size_t k = 0; k < 16; ++k) m.m[k] = f[at + k];
  return m;
}

// Adds to box the object-space box of where a leaf's field is not 0: the
// box around segment a..b grown by pad (a = b = 0, pad 1 for an
// ellipsoid's unit sphere) in the leaf's space, through objectFromSpace.
void AddBlobBound(Box& box, const Xform& objectFromSpace, const DVec3& a, const DVec3& b, double pad) {
  const DVec3 lo = glm::min(a, b) - DVec3(pad), hi = glm::max(a, b) + DVec3(pad);
  for (int k = 0; k < 8; ++k)
    box.Add(objectFromSpace.Point(DVec3((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z)));
}

}  // namespace

bool BlobbyField::Parse(int nLeaf, ri::Ints code, ri::Floats floats, ri::Strings strings, std::string* error,
                        std::vector<std::string>& warnings) {
  items_.clear();
  leafCount_ = 0;
  anyOp_ = false;
  bound_ = Box{};
  size_t c = 0;
  auto need = [&](size_t n) { return c + n <= code.size(); };
  auto floatsAt = [&](int f, size_t n) { return f >= 0 && size_t(f) + n <= floats.size(); };
  auto fail = [&](const std::string& why) {
    *error = "instruction " + std::to_string(items_.size()) + ": " + why;
    return false;
  };
  while (c < code.size()) {
    const int opcode = code[c++];
    Item it;
    if (opcode >= 1000) {
      it.leaf = leafCount_++;
      if (opcode == 1000) {
        if (!need(1) || !floatsAt(code[c], 1)) return fail("constant: float index out of range");
        it.kind = kConstant, it.value = floats[size_t(code[c++])];
      } else if (opcode == 1001) {
        if (!need(1) || !floatsAt(code[c], 16)) return fail("ellipsoid: float index out of range");
        const Xform m = MatrixAt(floats, size_t(code[c++]));
        if (m.Det3() == 0) return fail("ellipsoid: singular matrix");
        it.kind = kEllipsoid, it.spaceFromObject = m.Inverse();
        AddBlobBound(bound_, m, DVec3(0), DVec3(0), 1);
      } else if (opcode == 1002) {
        if (!need(1) || !floatsAt(code[c], 23)) return fail("segment: float index out of range");
        const size_t f = size_t(code[c++]);
        const Xform m = MatrixAt(floats, f + 7);
        const double radius = floats[f + 6];
        if (m.Det3() == 0 || !(radius > 0)) return fail("segment: singular matrix or radius not positive");
        it.kind = kSegment, it.spaceFromObject = m.Inverse();
        it.a = DVec3(floats[f], floats[f + 1], floats[f + 2]), it.b = DVec3(floats[f + 3], floats[f + 4], floats[f + 5]);
        it.invRadius2 = 1 / (radius * radius);
        AddBlobBound(bound_, m, it.a, it.b, radius);
      } else if (opcode == 1003) {
        if (!need(2) || code[c] < 0 || size_t(code[c]) >= strings.size() || !floatsAt(code[c + 1], 4))
          return fail("repelling plane: index out of range");
        warnings.push_back("repelling planes (1003, depth map \"" + strings[size_t(code[c])] +
                           "\") are not supported: their field is 0");
        c += 2;
        it.kind = kZero;
      } else if (opcode == 9000) {
        // A dynamic blob op (AIR's, which Aqsis reads too): a count, then
        // that many operands, the first the string index of the plugin's
        // name. Plugins are not loaded; like Aqsis without the plugin, the
        // leaf adds nothing and the rest of the Blobby renders.
        if (!need(1) || code[c] < 1 || !need(size_t(code[c]) + 1)) return fail("dynamic blob op: bad operand count");
        const int n = code[c++], name = code[c];
        const std::string plugin = name >= 0 && size_t(name) < strings.size() ? strings[size_t(name)] : "?";
        warnings.push_back("dynamic blob ops (9000, plugin \"" + plugin + "\") are not supported: their field is 0");
        c += size_t(n);
        it.kind = kZero;
      } else {
        return fail("unknown primitive field " + std::to_string(opcode));
      }
    } else if (opcode >= 0 && opcode <= 7) {
      it.kind = kOp, it.op = opcode;
      anyOp_ = true;
      int n = opcode <= 3 ? -1 : opcode <= 5 ? 2 : 1;
      if (n < 0) {
        if (!need(1) || code[c] < 1) return fail("operation " + std::to_string(opcode) + ": needs a positive count");
        n = code[c++];
      }
      if (!need(size_t(n))) return fail("operation " + std::to_string(opcode) + ": the code ends inside it");
      for (int k = 0; k < n; ++k) {
        const int a = code[c++];
        if (a < 0 || size_t(a) >= items_.size()) return fail("operand " + std::to_string(a) + " is not an earlier instruction");
        it.args.push_back(a);
      }
    } else {
      return fail("unknown opcode " + std::to_string(opcode));
    }
    items_.push_back(std::move(it));
  }
  if (items_.empty()) return *error = "no instructions", false;
  if (leafCount_ != nLeaf)
    warnings.push_back("the code has " + std::to_string(leafCount_) + " primitive fields, not " + std::to_string(nLeaf));
  return true;
}

double BlobbyField::Eval(const DVec3& p, double* leafValues) const {
  // Small programs: values of every instruction on the stack.
  double local[64];
  std::vector<double> heap;
  double* v = local;
  if (items_.size() > 64) heap.resize(items_.size()), v = heap.data();
  double sum = 0;
  for (size_t i = 0; i < items_.size(); ++i) {
    const Item& it = items_[i];
    double x = 0;
    switch (it.kind) {
      case kConstant: x = it.value; break;
      case kZero: x = 0; break;
      case kEllipsoid: {
        const DVec3 q = it.spaceFromObject.Point(p);
        x = Falloff(glm::dot(q, q));
        break;
      }
      case kSegment: {
        const DVec3 q = it.spaceFromObject.Point(p), ab = it.b - it.a;
        const double len2 = glm::dot(ab, ab);
        const double t = len2 > 0 ? std::clamp(glm::dot(q - it.a, ab) / len2, 0.0, 1.0) : 0.0;
        const DVec3 d = q - (it.a + t * ab);
        x = Falloff(glm::dot(d, d) * it.invRadius2);
        break;
      }
      case kOp: {
        const std::vector<int>& a = it.args;
        switch (it.op) {
          case 0: for (int k : a) x += v[k]; break;
          case 1: x = 1; for (int k : a) x *= v[k]; break;
          case 2: x = v[a[0]]; for (int k : a) x = std::max(x, v[k]); break;
          case 3: x = v[a[0]]; for (int k : a) x = std::min(x, v[k]); break;
          case 4: x = v[a[1]] != 0 ? v[a[0]] / v[a[1]] : 0; break;
          case 5: x = v[a[0]] - v[a[1]]; break;
          case 6: x = -v[a[0]]; break;
          default: x = v[a[0]]; break;
        }
        break;
      }
    }
    v[i] = x;
    if (it.leaf >= 0) {
      sum += x;
      if (leafValues) leafValues[it.leaf] = x;
    }
  }
  return anyOp_ ? v[items_.size() - 1] : sum;
}

namespace {

// The lattice of field values the surface is extracted from.
struct Lattice {
  DVec3 origin{0};
  double h = 1;
  int nx = 0, ny = 0, nz = 0;  // cells per axis (points: n + 1)
  std::vector<double> f;
  int64_t Index(int x, int y, int z) const { return (int64_t(z) * (ny + 1) + y) * (nx + 1) + x; }
  DVec3 Point(int64_t i) const {
    const int64_t x = i % (nx + 1), y = (i / (nx + 1)) % (ny + 1), z = i / (int64_t(nx + 1) * (ny + 1));
    return origin + h * DVec3(double(x), double(y), double(z));
  }
};

// Where the field crosses the threshold on the lattice edge between inside
// point a and outside point b: regula falsi, a few steps, starting from
// the linear interpolation of the lattice values.
DVec3 Crossing(const BlobbyField& field, DVec3 a, double fa, DVec3 b, double fb) {
  const double T = BlobbyField::kThreshold;
  DVec3 p = a;
  for (int step = 0; step < 6; ++step) {
    const double t = std::clamp((fa - T) / (fa - fb), 0.0, 1.0);
    p = a + t * (b - a);
    const double fp = field.Eval(p);
    if (std::abs(fp - T) < 1e-7) break;
    if (fp > T) a = p, fa = fp;
    else b = p, fb = fp;
  }
  return p;
}

}  // namespace

BlobbyMesh PolygoniseBlobby(const BlobbyField& field, int cells, const ri::ParamList& params,
                            std::vector<std::string>& warnings) {
  BlobbyMesh mesh;
  const Box& box = field.Bound();
  if (box.Empty()) {
    warnings.push_back("no ellipsoid or segment: nothing to render");
    return mesh;
  }
  // One empty cell beyond the bound on every side, so the surface is closed.
  Lattice L;
  const DVec3 extent = box.hi - box.lo;
  L.h = std::max({extent.x, extent.y, extent.z}) / std::max(cells, 2);
  L.origin = box.lo - DVec3(L.h);
  L.nx = int(std::ceil(extent.x / L.h)) + 2, L.ny = int(std::ceil(extent.y / L.h)) + 2, L.nz = int(std::ceil(extent.z / L.h)) + 2;
  L.f.resize(size_t(L.nx + 1) * (L.ny + 1) * (L.nz + 1));
  ParallelFor(0, L.nz + 1, 1, [&](int64_t z0, int64_t z1) {
    for (int64_t z = z0; z < z1; ++z)
      for (int y = 0; y <= L.ny; ++y)
        for (int x = 0; x <= L.nx; ++x) {
          const int64_t i = L.Index(x, y, int(z));
          L.f[size_t(i)] = field.Eval(L.Point(i));
        }
  });

  const double T = BlobbyField::kThreshold;
  std::vector<DVec3> points;
  std::unordered_map<uint64_t, int> edgeVertex;  // lattice edge (lo * count + hi) -> vertex
  const uint64_t count = uint64_t(L.f.size());
  auto vertexOn = [&](int64_t in, int64_t out) {
    const uint64_t key = uint64_t(std::min(in, out)) * count + uint64_t(std::max(in, out));
    auto [it, added] = edgeVertex.emplace(key, int(points.size()));
    if (added) points.push_back(Crossing(field, L.Point(in), L.f[size_t(in)], L.Point(out), L.f[size_t(out)]));
    return it->second;
  };
  const double minArea2 = 1e-14 * L.h * L.h * L.h * L.h;
  // A triangle of edge vertices, wound so that its normal points outward
  // (towards `outside`, a lattice point outside the surface).
  auto triangle = [&](int a, int b, int c, const DVec3& outward) {
    if (a == b || b == c || a == c) return;
    const DVec3 n = glm::cross(points[size_t(b)] - points[size_t(a)], points[size_t(c)] - points[size_t(a)]);
    if (glm::dot(n, n) <= minArea2) return;  // a sliver where the surface passes through a lattice point
    // The mesh stores float points, and PointsPolygons skips (with a
    // warning) the triangles that have no area there: drop them here.
    if (!TriangleHasArea(DVec3(glm::vec3(points[size_t(a)])), DVec3(glm::vec3(points[size_t(b)])),
                         DVec3(glm::vec3(points[size_t(c)]))))
      return;
    if (glm::dot(n, outward) < 0) std::swap(b, c);
    mesh.nVertices.push_back(3);
    mesh.vertices.insert(mesh.vertices.end(), {a, b, c});
  };
  // Six tetrahedra around the cube's diagonal 0-7 (corner = x + 2y + 4z):
  // neighbouring cubes cut their shared faces along the same diagonals.
  static const int kTets[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7}, {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};
  for (int z = 0; z < L.nz; ++z)
    for (int y = 0; y < L.ny; ++y)
      for (int x = 0; x < L.nx; ++x) {
        int64_t corner[8];
        int inside = 0;
        for (int k = 0; k < 8; ++k) {
          corner[k] = L.Index(x + (k & 1), y + ((k >> 1) & 1), z + ((k >> 2) & 1));
          inside += L.f[size_t(corner[k])] > T;
        }
        if (inside == 0 || inside == 8) continue;
        for (const auto& tet : kTets) {
          int64_t in[4], out[4];
          int ni = 0, no = 0;
          for (int k : tet) (L.f[size_t(corner[k])] > T ? in[ni++] : out[no++]) = corner[k];
          if (ni == 0 || no == 0) continue;
          const DVec3 outward = L.Point(out[0]) - L.Point(in[0]);
          if (ni == 1) {
            triangle(vertexOn(in[0], out[0]), vertexOn(in[0], out[1]), vertexOn(in[0], out[2]), outward);
          } else if (no == 1) {
            triangle(vertexOn(in[0], out[0]), vertexOn(in[1], out[0]), vertexOn(in[2], out[0]), outward);
          } else {
            // Two in, two out: the quad a0-b0, a0-b1, a1-b1, a1-b0 in order around it.
            const int q0 = vertexOn(in[0], out[0]), q1 = vertexOn(in[0], out[1]);
            const int q2 = vertexOn(in[1], out[1]), q3 = vertexOn(in[1], out[0]);
            triangle(q0, q1, q2, outward);
            triangle(q0, q2, q3, outward);
          }
        }
      }
  if (mesh.nVertices.empty()) return mesh;

  // Normals: the field's gradient (it falls outward), by central differences.
  const size_t nv = points.size();
  std::vector<float> P(nv * 3), N(nv * 3);
  const int leaves = field.Leaves();
  // Per-leaf weights at each vertex, only when a vertex/varying variable
  // needs them, and within a bound (nv x leaves grows with the input).
  const auto blends = [&](const ri::Param& p) {
    const ri::StorageClass sc = p.decl.storage;
    return p.name != "P" && p.name != "N" && (sc == ri::StorageClass::Vertex || sc == ri::StorageClass::Varying) &&
           !p.floats.empty() && leaves > 0 && p.floats.size() % size_t(leaves) == 0;
  };
  bool blending = std::any_of(params.begin(), params.end(), blends);
  constexpr size_t kMaxWeights = size_t(1) << 26;  // 512 MB of doubles
  if (blending && nv * size_t(leaves) > kMaxWeights) {
    warnings.push_back(std::to_string(leaves) + " leaves x " + std::to_string(nv) +
                       " vertices is too many to blend per-leaf primitive variables; they are ignored");
    blending = false;
  }
  std::vector<double> weights(blending ? nv * size_t(leaves) : 0);
  const double e = 1e-3 * L.h;
  ParallelFor(0, int64_t(nv), 256, [&](int64_t begin, int64_t end) {
    std::vector<double> w(size_t(std::max(leaves, 1)));
    for (int64_t i = begin; i < end; ++i) {
      const DVec3 p = points[size_t(i)];
      (void)field.Eval(p, w.data());
      if (blending)
        for (int k = 0; k < leaves; ++k) weights[size_t(i) * size_t(leaves) + size_t(k)] = std::max(w[size_t(k)], 0.0);
      DVec3 g(field.Eval(p - DVec3(e, 0, 0)) - field.Eval(p + DVec3(e, 0, 0)),
              field.Eval(p - DVec3(0, e, 0)) - field.Eval(p + DVec3(0, e, 0)),
              field.Eval(p - DVec3(0, 0, e)) - field.Eval(p + DVec3(0, 0, e)));
      const double len = glm::length(g);
      g = len > 0 ? g / len : DVec3(0, 0, 1);
      for (int k = 0; k < 3; ++k) P[size_t(i) * 3 + size_t(k)] = float(p[k]), N[size_t(i) * 3 + size_t(k)] = float(g[k]);
    }
  });
  ri::Declaration vertexPoint{ri::StorageClass::Vertex, ri::ParamType::Point, 1};
  mesh.params.Add("P", vertexPoint).floats = std::move(P);
  mesh.params.Add("N", ri::Declaration{ri::StorageClass::Vertex, ri::ParamType::Normal, 1}).floats = std::move(N);

  for (const ri::Param& p : params) {
    if (p.name == "P" || p.name == "N") continue;
    const ri::StorageClass sc = p.decl.storage;
    if (sc == ri::StorageClass::Constant || sc == ri::StorageClass::Uniform) {
      ri::Param& q = mesh.params.params.emplace_back(p);
      q.decl.storage = ri::StorageClass::Constant;
    } else if (blends(p)) {
      if (!blending) continue;  // too many to blend: warned above
      // Each mesh vertex: the leaves' values weighted by their fields there.
      const size_t per = p.floats.size() / size_t(leaves);
      ri::Param& q = mesh.params.Add(p.name, p.decl);
      q.decl.storage = ri::StorageClass::Vertex;
      q.floats.assign(nv * per, 0.f);
      for (size_t i = 0; i < nv; ++i) {
        double wsum = 0;
        for (int k = 0; k < leaves; ++k) wsum += weights[i * size_t(leaves) + size_t(k)];
        for (size_t c = 0; c < per; ++c) {
          double s = 0;
          for (int k = 0; k < leaves; ++k) s += weights[i * size_t(leaves) + size_t(k)] * p.floats[size_t(k) * per + c];
          q.floats[i * per + c] = float(wsum > 0 ? s / wsum : p.floats[c]);
        }
      }
    } else {
      warnings.push_back("primitive variable \"" + p.name + "\" of this class or type is not supported, ignored");
    }
  }
  return mesh;
}

}  // namespace shl::reyes
