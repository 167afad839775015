#include "renderer/reyes/subdiv.h"

#include <algorithm>
#include <array>
#include <unordered_map>
#include <cmath>
#include <mutex>
#include <numeric>

#include <opensubdiv/bfr/refinerSurfaceFactory.h>
#include <opensubdiv/bfr/surface.h>
#include <opensubdiv/far/error.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

namespace shl::reyes {

namespace Bfr = OpenSubdiv::Bfr;
namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;
using PointDesc = Bfr::Surface<double>::PointDescriptor;

// Where a primitive variable of the mesh lives: the vertex channel (the
// limit surface's own interpolation; P is its first three values), the
// varying channel (bilinear over each face) or the face-varying one.
enum class SubdivChannel { Vertex = 0, Varying = 1, FaceVarying = 2 };

struct SubdivVar {
  std::string name;
  int comps = 1;
  SubdivChannel channel = SubdivChannel::Vertex;
  int offset = 0;  // within a point of its channel
};

struct SubdivMesh {
  struct Face {
    int index = 0;     // in the RIB's face list
    int subFaces = 1;  // quadrilateral sub-faces (n for an n-sided face, 1 for a quad)
    // --- texsub: OpenSubdiv's derivatives are those of its points
    // (FaceDerivativesExact).
    bool exactDerivatives = false;
    Bfr::Surface<double> surface[3];  // per SubdivChannel
    std::vector<double> points[3];    // patch points per channel
    // Per sub-face, its four sides (v=0, u=1, v=1, u=0): the mesh edge or
    // inner edge each lies on (an index into the mesh's edges), and the
    // parts of that edge one side is (2 for the halves an n-sided face's
    // sub-faces have, else 1).
    std::vector<std::array<int, 4>> sideEdge, sideParts;
    int firstSub = 0;  // index of its first sub-face among the mesh's
  };
  std::vector<Face> faces;
  int edges = 0, subFaces = 0;
  std::vector<SubdivVar> vars;
  int stride[3] = {3, 0, 0};  // values per point of each channel
};

// Dicing rates of one mesh, fixed at once for all its faces: each edge
// gets a power of two of micropolygons from its own length on screen, each
// sub-face a power of two at least as large as its sides' and its own
// need. A sub-face then dices finer than a neighbour only by whole powers
// of two, and moves its extra vertices on a shared side onto the side's
// coarser polyline (SubdivFace::Dice): both faces draw the same line along
// the edge, without cracks, whatever their rates.
struct SubdivDiceRate {
  std::once_flag once;
  std::vector<double> edgeCount;  // per mesh edge: micropolygons along the whole edge
  // --- meshspeed: per sub-face: micropolygons along u and along v (each
  // from its own direction's length: a face foreshortened on screen dices
  // fewer across than along)
  std::vector<double> subCountU, subCountV;
};

namespace {

constexpr int kRateLattice = 4;  // cells per side when measuring a face for the mesh's rate

void Evaluate(const SubdivMesh::Face& f, const SubdivMesh& m, SubdivChannel c, int offset, int comps,
              const double uv[2], double* out) {
  const int k = int(c);
  f.surface[k].Evaluate(uv, f.points[k].data() + offset, PointDesc(comps, m.stride[k]), out);
}

// --- texsub: whether OpenSubdiv's derivatives of face f (its vertex
// surface s) are those of its points. They are on regular (and bilinear)
// patches; an irregular face's surface is a tree of patches, B-spline
// patches but for Gregory patches at extraordinary vertices, whose
// derivatives OpenSubdiv gives only approximately (half a percent off
// around a cube cage's corners). So a Catmull-Clark quad irregular only
// by creases is exact: each corner interior, of valence 4, not sharp, no
// hole around it, with no crease or one running straight through it (two
// opposite edges of one sharpness).
bool FaceDerivativesExact(const Far::TopologyLevel& level, Sdc::SchemeType scheme, int f,
                          const Bfr::Surface<double>& s) {
  if (s.IsRegular() || s.IsLinear()) return true;
  const auto corners = level.GetFaceVertices(f);
  if (scheme != Sdc::SCHEME_CATMARK || corners.size() != 4) return false;
  for (const int v : corners) {
    const auto edges = level.GetVertexEdges(v);
    if (level.IsVertexBoundary(v) || level.IsVertexNonManifold(v) || edges.size() != 4 ||
        level.GetVertexSharpness(v) != 0)
      return false;
    for (const int g : level.GetVertexFaces(v))
      if (level.IsFaceHole(g)) return false;
    const float a = level.GetEdgeSharpness(edges[0]), b = level.GetEdgeSharpness(edges[1]);
    const float c = level.GetEdgeSharpness(edges[2]), d = level.GetEdgeSharpness(edges[3]);
    const bool smooth = a == 0 && b == 0 && c == 0 && d == 0;
    const bool straight = (a > 0 && a == c && b == 0 && d == 0) || (b > 0 && b == d && a == 0 && c == 0);
    if (!smooth && !straight) return false;
  }
  return true;
}

// OpenSubdiv reports through global callbacks; while a mesh is being built
// they write into that thread's message (libraries never print).
thread_local std::string* tlsMessages = nullptr;

void Collect(const char* message) {
  if (!tlsMessages) return;
  if (!tlsMessages->empty()) *tlsMessages += "; ";
  *tlsMessages += message;
}

void InstallCallbacks() {
  static std::once_flag once;
  std::call_once(once, [] {
    Far::SetErrorCallback([](Far::ErrorType, const char* message) { Collect(message); });
    Far::SetWarningCallback([](const char* message) { Collect(message); });
  });
}

// Raster point of a camera-space point clamped to the screen and its
// filter margin (points far off screen count as on its border), or false
// behind the eye.
bool ClampedRaster(const Camera& camera, const DVec3& c, DVec3* r) {
  if (camera.perspective && c.z <= camera.hither) return false;
  *r = camera.ToClampedRaster(c);
  return true;
}

// The smallest power of two at least len / microSide (at least 1).
double PowerOfTwoCount(double len, double microSide) {
  const double raw = std::clamp(std::ceil(len / microSide), 1.0, double(1 << 20));
  double count = 1;
  while (count < raw) count *= 2;
  return count;
}

// (u, v) on side `side` (v=0, u=1, v=1, u=0) of a sub-face at parameter t.
void SidePoint(int side, double t, double* u, double* v) {
  *u = side == 1 ? 1 : side == 3 ? 0 : t;
  *v = side == 0 ? 0 : side == 2 ? 1 : t;
}

// Loop meshes' faces are triangles, which Bfr parameterizes over the
// triangle u, v >= 0, u + v <= 1 with no sub-faces of its own: they are
// cut like an n-sided face into 3 quadrilaterals, sub-face k from corner k
// (its (0, 0)) by the midpoints of its two edges at (1, 0) (edge k) and
// (0, 1) (edge k - 1) to the centre at (1, 1), bilinear in between.
bool TriangleSubFaces(const Bfr::Parameterization& p) { return p.GetType() == Bfr::Parameterization::TRI; }

// Face coordinates of (u, v) on sub-face `sub` of a face with parameterization p.
void SubFaceToCoord(const Bfr::Parameterization& p, int sub, const double uv[2], double out[2]) {
  if (TriangleSubFaces(p)) {
    double c[4][2];
    p.GetVertexCoord(sub, c[0]);
    p.GetEdgeCoord(sub, 0.5, c[1]);
    p.GetCenterCoord(c[2]);
    p.GetEdgeCoord((sub + 2) % 3, 0.5, c[3]);
    const double u = uv[0], v = uv[1];
    for (int k = 0; k < 2; ++k)
      out[k] = (1 - u) * (1 - v) * c[0][k] + u * (1 - v) * c[1][k] + u * v * c[2][k] + (1 - u) * v * c[3][k];
  } else if (p.HasSubFaces()) {
    p.ConvertNormalizedSubFaceToCoord(sub, uv, out);
  } else {
    out[0] = uv[0], out[1] = uv[1];
  }
}

void ComputeRates(const SubdivFace& proto, const Camera& camera, double microSide, SubdivDiceRate& rate) {
  const SubdivMesh& mesh = *proto.mesh;
  SubdivFace f = proto;
  const int k = kRateLattice;
  std::vector<DVec3> pts(size_t(k + 1) * (k + 1));
  std::vector<double> edgeLen(size_t(mesh.edges), 0.0), subLenU(size_t(mesh.subFaces), 0.0),
      subLenV(size_t(mesh.subFaces), 0.0);
  for (size_t fi = 0; fi < mesh.faces.size(); ++fi) {
    const SubdivMesh::Face& face = mesh.faces[fi];
    for (int sub = 0; sub < face.subFaces; ++sub) {
      f.face = int(fi), f.subFace = sub;
      bool inFront = true;
      for (int j = 0; j <= k && inFront; ++j)
        for (int i = 0; i <= k && inFront; ++i)
          inFront = ClampedRaster(camera, f.cameraFromObject.Point(f.Eval(double(i) / k, double(j) / k)),
                                  &pts[size_t(j) * (k + 1) + i]);
      if (!inFront) continue;  // pieces behind the eye: the minimum
      // The sub-face's own need along u and along v: its longest lattice
      // step that way times the steps.
      double longestU = 0, longestV = 0;
      for (int j = 0; j <= k; ++j)
        for (int i = 0; i < k; ++i) {
          longestU = std::max(longestU, k * glm::length(pts[size_t(j) * (k + 1) + i + 1] - pts[size_t(j) * (k + 1) + i]));
          longestV = std::max(longestV, k * glm::length(pts[size_t(i + 1) * (k + 1) + j] - pts[size_t(i) * (k + 1) + j]));
        }
      subLenU[size_t(face.firstSub + sub)] = longestU;
      subLenV[size_t(face.firstSub + sub)] = longestV;
      // Each side's length along its lattice row, for the whole edge.
      for (int side = 0; side < 4; ++side) {
        double len = 0;
        for (int i = 0; i < k; ++i) {
          const int a = side == 0 ? i : side == 1 ? i * (k + 1) + k : side == 2 ? k * (k + 1) + i : i * (k + 1);
          const int b = side == 0 || side == 2 ? a + 1 : a + k + 1;
          len += glm::length(pts[size_t(b)] - pts[size_t(a)]);
        }
        const size_t e = size_t(face.sideEdge[size_t(sub)][size_t(side)]);
        edgeLen[e] = std::max(edgeLen[e], len * face.sideParts[size_t(sub)][size_t(side)]);
      }
    }
  }
  // An edge split into halves by an n-sided face needs at least 2.
  std::vector<int> parts(edgeLen.size(), 1);
  for (const SubdivMesh::Face& face : mesh.faces)
    for (size_t sub = 0; sub < face.sideEdge.size(); ++sub)
      for (size_t side = 0; side < 4; ++side)
        parts[size_t(face.sideEdge[sub][side])] = std::max(parts[size_t(face.sideEdge[sub][side])], face.sideParts[sub][side]);
  rate.edgeCount.resize(edgeLen.size());
  for (size_t e = 0; e < edgeLen.size(); ++e) rate.edgeCount[e] = std::max(PowerOfTwoCount(edgeLen[e], microSide), double(parts[e]));
  rate.subCountU.resize(subLenU.size()), rate.subCountV.resize(subLenV.size());
  for (size_t fi = 0; fi < mesh.faces.size(); ++fi) {
    const SubdivMesh::Face& face = mesh.faces[fi];
    for (int sub = 0; sub < face.subFaces; ++sub) {
      const size_t at = size_t(face.firstSub + sub);
      double cu = PowerOfTwoCount(subLenU[at], microSide), cv = PowerOfTwoCount(subLenV[at], microSide);
      // At least as fine as the edges of its sides (0 and 2 run along u, 1 and 3 along v).
      for (int side = 0; side < 4; ++side) {
        double& c = side == 0 || side == 2 ? cu : cv;
        c = std::max(c, rate.edgeCount[size_t(face.sideEdge[size_t(sub)][size_t(side)])] /
                            face.sideParts[size_t(sub)][size_t(side)]);
      }
      rate.subCountU[at] = cu, rate.subCountV[at] = cv;
    }
  }
}

// Finds, for each side of each sub-face, the edge it lies on: for a quad
// the mesh edge between two of its corners; for an n-sided face's sub-face
// half a mesh edge (corner to edge midpoint, 2 parts) or an inner edge
// (edge midpoint to centre, shared with the neighbouring sub-face). Sides
// are told apart by their ends in OpenSubdiv's face coordinates.
void ClassifySides(SubdivMesh::Face& face, const Bfr::Parameterization& param, const int* faceVerts,
                   std::unordered_map<int64_t, int>& ids, SubdivMesh& mesh) {
  const int n = param.GetFaceSize();
  auto near = [](const double a[2], const double b[2]) { return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) < 1e-6; };
  auto id = [&](int64_t key) {
    auto [it, added] = ids.emplace(key, mesh.edges);
    if (added) ++mesh.edges;
    return it->second;
  };
  // What a point in face coordinates is: corner c (0..n-1), midpoint of
  // edge e (n + e), the centre (2n), or none (-1).
  auto what = [&](const double p[2]) {
    for (int c = 0; c < n; ++c) {
      double q[2];
      param.GetVertexCoord(c, q);
      if (near(p, q)) return c;
      param.GetEdgeCoord(c, 0.5, q);
      if (near(p, q)) return n + c;
    }
    double q[2];
    param.GetCenterCoord(q);
    return near(p, q) ? 2 * n : -1;
  };
  face.sideEdge.assign(size_t(face.subFaces), {0, 0, 0, 0});
  face.sideParts.assign(size_t(face.subFaces), {1, 1, 1, 1});
  // Keys: a vertex pair (both below 2^31) for a mesh edge, a negative
  // number per face and midpoint for an inner edge (faces have fewer than
  // 4096 sides, SubdivisionFaces checks).
  auto meshEdge = [&](int64_t a, int64_t b) { return id(std::min(a, b) * (int64_t(1) << 31) + std::max(a, b)); };
  const int64_t inner = -1 - int64_t(mesh.faces.size()) * 8192;
  for (int sub = 0; sub < face.subFaces; ++sub)
    for (int side = 0; side < 4; ++side) {
      double ends[2][2];
      for (int e = 0; e < 2; ++e) {
        double u, v;
        SidePoint(side, e, &u, &v);
        const double uv[2] = {u, v};
        SubFaceToCoord(param, sub, uv, ends[e]);
      }
      int a = what(ends[0]), b = what(ends[1]);
      if (a > b) std::swap(a, b);
      int edge;
      if (b < n) {  // two corners: a mesh edge
        edge = meshEdge(faceVerts[a], faceVerts[b]);
      } else if (a < n && b < 2 * n) {  // a corner and a midpoint: half of that edge
        const int e = b - n;
        edge = meshEdge(faceVerts[e], faceVerts[(e + 1) % n]);
        face.sideParts[size_t(sub)][size_t(side)] = 2;
      } else {  // a midpoint and the centre (or unknown): this face's own
        edge = id(inner - a);
      }
      face.sideEdge[size_t(sub)][size_t(side)] = edge;
    }
}

}  // namespace

void SubdivFace::FaceCoord(double u, double v, double uv[2]) const {
  const Bfr::Parameterization p = mesh->faces[size_t(face)].surface[0].GetParameterization();
  const double sub[2] = {u, v};
  SubFaceToCoord(p, subFace, sub, uv);
}

DVec3 SubdivFace::Eval(double u, double v) const {
  double uv[2], P[3];
  FaceCoord(u, v, uv);
  Evaluate(mesh->faces[size_t(face)], *mesh, SubdivChannel::Vertex, 0, 3, uv, P);
  return {P[0], P[1], P[2]};
}

namespace {

// --- texsub: FaceCoord's map from a sub-face's (u, v) to face coordinates
// is bilinear (for quads the identity, for the sub-faces of an n-sided
// face a scale and a shift, for a triangle's sub-faces the quad of a
// corner, two edge midpoints and the centre), so its corners give its
// derivatives everywhere.
struct SubFaceMap {
  double c00[2], c10[2], c01[2], c11[2];

  explicit SubFaceMap(const SubdivFace& f) {
    f.FaceCoord(0, 0, c00), f.FaceCoord(1, 0, c10), f.FaceCoord(0, 1, c01), f.FaceCoord(1, 1, c11);
  }
  // d(face coordinates)/du and /dv at (u, v).
  void Jacobian(double u, double v, double du[2], double dv[2]) const {
    for (int k = 0; k < 2; ++k) {
      du[k] = (1 - v) * (c10[k] - c00[k]) + v * (c11[k] - c01[k]);
      dv[k] = (1 - u) * (c01[k] - c00[k]) + u * (c11[k] - c10[k]);
    }
  }
};

bool ExactDerivatives(const SubdivFace& f) { return f.mesh->faces[size_t(f.face)].exactDerivatives; }

// The limit point at (u, v) (as SubdivFace::Eval gives it) and its
// derivatives along the sub-face's u and v, from one evaluation (the face
// must have ExactDerivatives).
void EvalWithDerivatives(const SubdivFace& f, const SubFaceMap& map, double u, double v, DVec3& P, DVec3& dPdu,
                         DVec3& dPdv) {
  const SubdivMesh::Face& face = f.mesh->faces[size_t(f.face)];
  double uv[2], p[3], ds[3], dt[3], ju[2], jv[2];
  f.FaceCoord(u, v, uv);
  face.surface[0].Evaluate(uv, face.points[0].data(), PointDesc(3, f.mesh->stride[0]), p, ds, dt);
  map.Jacobian(u, v, ju, jv);
  P = DVec3(p[0], p[1], p[2]);
  const DVec3 dS(ds[0], ds[1], ds[2]), dT(dt[0], dt[1], dt[2]);
  dPdu = ju[0] * dS + ju[1] * dT;
  dPdv = jv[0] * dS + jv[1] * dT;
}

}  // namespace

void SubdivFace::Derivatives(double u, double v, DVec3& dPdu, DVec3& dPdv) const {
  if (!ExactDerivatives(*this)) return ParametricSurface::Derivatives(u, v, dPdu, dPdv);
  DVec3 P;
  EvalWithDerivatives(*this, SubFaceMap(*this), u, v, P, dPdu, dPdv);
}

void SubdivFace::EvalLattice(double ua, double ub, int nu, double va, double vb, int nv, DVec3* P, DVec3* dPdu,
                             DVec3* dPdv) const {
  if ((!dPdu && !dPdv) || !ExactDerivatives(*this))
    return ParametricSurface::EvalLattice(ua, ub, nu, va, vb, nv, P, dPdu, dPdv);
  const SubFaceMap map(*this);
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double u = ua + (ub - ua) * i / (nu - 1), v = va + (vb - va) * j / (nv - 1);
      const size_t at = size_t(j) * size_t(nu) + size_t(i);
      DVec3 du, dv;
      EvalWithDerivatives(*this, map, u, v, P[at], du, dv);
      if (dPdu) dPdu[at] = du;
      if (dPdv) dPdv[at] = dv;
    }
}

bool SubdivFace::SetDiceRate(const Camera& camera, double microSide, int) {
  std::call_once(rate->once, [&] { ComputeRates(*this, camera, microSide, *rate); });
  const SubdivMesh::Face& f = mesh->faces[size_t(face)];
  // Per unit of u and v: each sub-face spans [0,1].
  rateU = rate->subCountU[size_t(f.firstSub + subFace)], rateV = rate->subCountV[size_t(f.firstSub + subFace)];
  return true;
}

void SubdivFace::Dice(int nu, int nv, const Camera& camera, Grid& g) const {
  ParametricSurface::Dice(nu, nv, camera, g);
  const SubdivMesh::Face& f = mesh->faces[size_t(face)];
  // Sides the neighbour dices coarser: vertices between the coarse ones
  // move onto the straight line between them (see SubdivDiceRate).
  for (int side = 0; side < 4; ++side) {
    const double coarse = rate->edgeCount[size_t(f.sideEdge[size_t(subFace)][size_t(side)])] /
                          f.sideParts[size_t(subFace)][size_t(side)];
    const bool alongU = side == 0 || side == 2;
    const double own = (alongU ? rate->subCountU : rate->subCountV)[size_t(f.firstSub + subFace)];
    const bool touches = side == 0 ? v0 == 0 : side == 1 ? u1 == 1 : side == 2 ? v1 == 1 : u0 == 0;
    if (coarse >= own || !touches) continue;
    const int n = alongU ? nu : nv;
    for (int k = 0; k < n; ++k) {
      const int i = alongU ? k : (side == 1 ? nu - 1 : 0), j = alongU ? (side == 2 ? nv - 1 : 0) : k;
      const double t = alongU ? u0 + (u1 - u0) * i / (nu - 1) : v0 + (v1 - v0) * j / (nv - 1);
      const double x = t * coarse, seg = std::min(std::floor(x), coarse - 1), frac = x - seg;
      if (frac < 1e-9 || frac > 1 - 1e-9) continue;  // a coarse vertex itself
      double ua, va, ub, vb;
      SidePoint(side, seg / coarse, &ua, &va);
      SidePoint(side, (seg + 1) / coarse, &ub, &vb);
      const DVec3 p = cameraFromObject.Point((1 - frac) * Eval(ua, va) + frac * Eval(ub, vb));
      const size_t idx = size_t(j) * size_t(nu) + size_t(i);
      g.P[idx * 3] = float(p.x), g.P[idx * 3 + 1] = float(p.y), g.P[idx * 3 + 2] = float(p.z);
      const DVec3 I = camera.perspective ? p : DVec3(0, 0, p.z);
      g.I[idx * 3] = float(I.x), g.I[idx * 3 + 1] = float(I.y), g.I[idx * 3 + 2] = float(I.z);
    }
  }
  std::vector<double> value;
  // The face coordinates of the grid's points, once for all variables.
  std::vector<double> faceUv(mesh->vars.empty() ? 0 : size_t(nu) * size_t(nv) * 2);
  for (int j = 0; j < nv && !faceUv.empty(); ++j)
    for (int i = 0; i < nu; ++i)
      FaceCoord(u0 + (u1 - u0) * i / (nu - 1), v0 + (v1 - v0) * j / (nv - 1), &faceUv[(size_t(j) * size_t(nu) + size_t(i)) * 2]);
  for (const SubdivVar& var : mesh->vars) {
    value.resize(size_t(var.comps));
    GridVar gv{var.name, var.comps, true, {}};
    std::vector<float>* dst = nullptr;
    if ((var.name == "Cs" || var.name == "Os") && var.comps == 3) dst = var.name == "Cs" ? &g.Cs : &g.Os;
    const bool st = (var.name == "s" || var.name == "t") && var.comps == 1;
    const bool stPair = var.name == "st" && var.comps == 2;
    if (!dst && !st && !stPair) {
      gv.values.assign(size_t(g.Size()) * size_t(var.comps), 0.f);
      dst = &gv.values;
    }
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const size_t idx = size_t(j) * size_t(nu) + size_t(i);
        Evaluate(f, *mesh, var.channel, var.offset, var.comps, &faceUv[idx * 2], value.data());
        if (st) {
          (var.name == "s" ? g.s : g.t)[idx] = float(value[0]);
        } else if (stPair) {
          g.s[idx] = float(value[0]), g.t[idx] = float(value[1]);
        } else {
          for (int c = 0; c < var.comps; ++c) (*dst)[idx * size_t(var.comps) + size_t(c)] = float(value[size_t(c)]);
        }
      }
    if (dst == &gv.values) g.vars.push_back(std::move(gv));
  }
}

void SubdivisionFaces(std::string_view schemeName, ri::Ints nVertices, ri::Ints vertices, ri::Strings tags,
                      ri::Ints nArgs, ri::Ints intArgs, ri::Floats floatArgs, const ri::ParamList& params,
                      std::vector<std::unique_ptr<ParametricSurface>>& out, std::vector<std::string>& warnings) {
  auto warn = [&](const std::string& m) { warnings.push_back("SubdivisionMesh \"" + std::string(schemeName) + "\": " + m); };
  Sdc::SchemeType scheme;
  if (schemeName == "catmull-clark") scheme = Sdc::SCHEME_CATMARK;
  else if (schemeName == "bilinear") scheme = Sdc::SCHEME_BILINEAR;
  else if (schemeName == "loop") scheme = Sdc::SCHEME_LOOP;  // --- lazyproc
  else return warn("only \"catmull-clark\", \"loop\" and \"bilinear\" are supported, skipped");

  const ri::Param* P = params.Find("P");
  if (!P || P->floats.empty() || P->floats.size() % 3 != 0) return warn("needs \"P\" points, skipped");
  const int nPoints = int(P->floats.size() / 3);
  size_t faceVertices = 0;
  for (size_t f = 0; f < nVertices.size(); ++f) {
    if (nVertices[f] < 3 || nVertices[f] >= 4096)
      return warn("face " + std::to_string(f) + " has " + std::to_string(nVertices[f]) +
                  " vertices (3 to 4095 can be subdivided), skipped");
    if (scheme == Sdc::SCHEME_LOOP && nVertices[f] != 3)
      return warn("face " + std::to_string(f) + " has " + std::to_string(nVertices[f]) +
                  " vertices (the Loop scheme subdivides triangles only), skipped");
    faceVertices += size_t(nVertices[f]);
  }
  if (faceVertices != vertices.size())
    return warn("the faces have " + std::to_string(faceVertices) + " vertices but " + std::to_string(vertices.size()) +
                " indices are given, skipped");
  for (size_t k = 0; k < vertices.size(); ++k)
    if (vertices[k] < 0 || vertices[k] >= nPoints)
      return warn("vertex index " + std::to_string(vertices[k]) + " is outside the " + std::to_string(nPoints) +
                  " points, skipped");

  // Tags.
  std::vector<int> creasePairs, corners, holes;
  std::vector<float> creaseWeights, cornerWeights;
  Sdc::Options options;
  options.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_NONE);  // RISpec: boundary faces are not drawn
  options.SetFVarLinearInterpolation(Sdc::Options::FVAR_LINEAR_CORNERS_PLUS1);
  if (nArgs.size() < 2 * tags.size()) return warn("tags without argument counts, skipped");
  size_t ia = 0, fa = 0;
  for (size_t t = 0; t < tags.size(); ++t) {
    const size_t ni = size_t(std::max(0, nArgs[2 * t])), nf = size_t(std::max(0, nArgs[2 * t + 1]));
    if (ia + ni > intArgs.size() || fa + nf > floatArgs.size()) return warn("tag arguments missing, skipped");
    const ri::Ints ints = intArgs.subspan(ia, ni);
    const ri::Floats floats = floatArgs.subspan(fa, nf);
    ia += ni, fa += nf;
    const std::string& tag = tags[t];
    auto pointsInRange = [&]() {
      for (int v : ints)
        if (v < 0 || v >= nPoints) return false;
      return true;
    };
    if (tag == "crease") {
      if (ni < 2 || nf < 1 || !pointsInRange()) {
        warn("a \"crease\" needs two or more vertex indices in range and a sharpness, ignored");
        continue;
      }
      // A chain of vertices: each consecutive pair is a creased edge.
      for (size_t k = 0; k + 1 < ni; ++k) {
        creasePairs.push_back(ints[k]), creasePairs.push_back(ints[k + 1]);
        creaseWeights.push_back(floats[0]);
      }
    } else if (tag == "corner") {
      if (nf < 1 || (nf != 1 && nf != ni) || !pointsInRange()) {
        warn("a \"corner\" needs vertex indices in range and one sharpness or one for each, ignored");
        continue;
      }
      for (size_t k = 0; k < ni; ++k) corners.push_back(ints[k]), cornerWeights.push_back(floats[nf == 1 ? 0 : k]);
    } else if (tag == "hole") {
      for (int f : ints) {
        if (f < 0 || size_t(f) >= nVertices.size()) warn("a \"hole\" names face " + std::to_string(f) + ", which is not in the mesh, ignored");
        else holes.push_back(f);
      }
    } else if (tag == "interpolateboundary") {
      // RISpec/PRMan: 1 (the default when no value is given) interpolates
      // boundary edges and corners, 2 only the edges, 0 neither.
      const int mode = ni ? ints[0] : 1;
      options.SetVtxBoundaryInterpolation(mode == 0   ? Sdc::Options::VTX_BOUNDARY_NONE
                                          : mode == 2 ? Sdc::Options::VTX_BOUNDARY_EDGE_ONLY
                                                      : Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
    } else if (tag == "facevaryinginterpolateboundary") {
      // PRMan's modes: 0 smooth everywhere, 1 sharp corners (default),
      // 2 sharp boundaries, 3 sharp corners only.
      const int mode = ni ? ints[0] : 1;
      options.SetFVarLinearInterpolation(mode == 0   ? Sdc::Options::FVAR_LINEAR_NONE
                                         : mode == 2 ? Sdc::Options::FVAR_LINEAR_BOUNDARIES
                                         : mode == 3 ? Sdc::Options::FVAR_LINEAR_CORNERS_ONLY
                                                     : Sdc::Options::FVAR_LINEAR_CORNERS_PLUS1);
    } else {
      warn("tag \"" + tag + "\" is not supported, ignored");
    }
  }

  // Primitive variables per channel, interleaved (P first in the vertex channel).
  auto mesh = std::make_shared<SubdivMesh>();
  std::vector<const ri::Param*> channelParams[3];
  bool anyUniform = false;
  for (const ri::Param& p : params) {
    if (p.name == "P" || p.floats.empty() || ri::IsStringType(p.decl.type) || ri::IsIntType(p.decl.type)) continue;
    const ri::StorageClass sc = p.decl.storage;
    if (sc == ri::StorageClass::Constant) continue;
    if (sc == ri::StorageClass::Uniform) {
      anyUniform = true;
      continue;
    }
    if (p.name == "N" || p.name == "Pw" || p.name == "Pz") {
      warn("\"" + p.name + "\" is not supported on subdivision meshes (normals come from the limit surface), ignored");
      continue;
    }
    const SubdivChannel c = sc == ri::StorageClass::Vertex    ? SubdivChannel::Vertex
                            : sc == ri::StorageClass::Varying ? SubdivChannel::Varying
                                                              : SubdivChannel::FaceVarying;
    const int comps = p.decl.ValuesPerElement();
    const size_t count = c == SubdivChannel::FaceVarying ? faceVertices : size_t(nPoints);
    if (p.floats.size() != count * size_t(comps)) {
      warn("\"" + p.name + "\" has " + std::to_string(p.floats.size()) + " values, not " +
           std::to_string(count * size_t(comps)) + ", ignored");
      continue;
    }
    mesh->vars.push_back({p.name, comps, c, mesh->stride[int(c)]});
    mesh->stride[int(c)] += comps;
    channelParams[int(c)].push_back(&p);
  }
  std::vector<double> data[3];
  for (int c = 0; c < 3; ++c) {
    const size_t count = c == int(SubdivChannel::FaceVarying) ? faceVertices : size_t(nPoints);
    data[c].assign(count * size_t(mesh->stride[c]), 0.0);
  }
  for (int i = 0; i < nPoints; ++i)
    for (int k = 0; k < 3; ++k) data[0][size_t(i) * size_t(mesh->stride[0]) + size_t(k)] = P->floats[size_t(i) * 3 + size_t(k)];
  for (const SubdivVar& var : mesh->vars) {
    const int c = int(var.channel);
    const ri::Param* p = *std::find_if(channelParams[c].begin(), channelParams[c].end(),
                                       [&](const ri::Param* q) { return q->name == var.name; });
    const size_t count = data[c].size() / size_t(mesh->stride[c]);
    for (size_t i = 0; i < count; ++i)
      for (int k = 0; k < var.comps; ++k)
        data[c][i * size_t(mesh->stride[c]) + size_t(var.offset + k)] = p->floats[i * size_t(var.comps) + size_t(k)];
  }

  // The topology; OpenSubdiv's complaints become one warning.
  Far::TopologyDescriptor desc;
  desc.numVertices = nPoints;
  desc.numFaces = int(nVertices.size());
  desc.numVertsPerFace = nVertices.data();
  desc.vertIndicesPerFace = vertices.data();
  desc.numCreases = int(creaseWeights.size());
  desc.creaseVertexIndexPairs = creasePairs.data();
  desc.creaseWeights = creaseWeights.data();
  desc.numCorners = int(corners.size());
  desc.cornerVertexIndices = corners.data();
  desc.cornerWeights = cornerWeights.data();
  desc.numHoles = int(holes.size());
  desc.holeIndices = holes.data();
  std::vector<int> fvarIndices(faceVertices);
  std::iota(fvarIndices.begin(), fvarIndices.end(), 0);
  Far::TopologyDescriptor::FVarChannel fvar;
  fvar.numValues = int(faceVertices);
  fvar.valueIndices = fvarIndices.data();
  const bool hasFVar = mesh->stride[2] > 0;
  if (hasFVar) desc.numFVarChannels = 1, desc.fvarChannels = &fvar;
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  InstallCallbacks();
  std::string messages;
  tlsMessages = &messages;
  std::unique_ptr<Far::TopologyRefiner> refiner(Factory::Create(desc, Factory::Options(scheme, options)));
  tlsMessages = nullptr;
  if (!refiner) return warn("OpenSubdiv refused the mesh (" + (messages.empty() ? std::string("bad topology") : messages) + "), skipped");
  if (!messages.empty()) warn("OpenSubdiv: " + messages);

  Bfr::RefinerSurfaceFactory<> factory(*refiner);
  std::vector<size_t> faceStart(nVertices.size());
  for (size_t f = 1; f < nVertices.size(); ++f) faceStart[f] = faceStart[f - 1] + size_t(nVertices[f - 1]);
  std::unordered_map<int64_t, int> edgeIds;
  for (int f = 0; f < int(nVertices.size()); ++f) {
    if (!factory.FaceHasLimitSurface(f)) continue;
    SubdivMesh::Face face;
    face.index = f;
    if (!factory.InitVertexSurface<double>(f, &face.surface[0])) continue;
    if (mesh->stride[1] && !factory.InitVaryingSurface<double>(f, &face.surface[1])) continue;
    if (hasFVar && !factory.InitFaceVaryingSurface<double>(f, &face.surface[2], 0)) continue;
    for (int c = 0; c < 3; ++c) {
      if (!mesh->stride[c]) continue;
      const PointDesc desc(mesh->stride[c]);
      face.points[c].resize(size_t(face.surface[c].GetNumPatchPoints()) * size_t(mesh->stride[c]));
      face.surface[c].PreparePatchPoints(data[c].data(), desc, face.points[c].data(), desc);
    }
    face.exactDerivatives = FaceDerivativesExact(refiner->GetLevel(0), scheme, f, face.surface[0]);
    const Bfr::Parameterization param = face.surface[0].GetParameterization();
    face.subFaces = param.HasSubFaces() || TriangleSubFaces(param) ? param.GetFaceSize() : 1;
    face.firstSub = mesh->subFaces;
    mesh->subFaces += face.subFaces;
    ClassifySides(face, param, &vertices[faceStart[size_t(f)]], edgeIds, *mesh);
    mesh->faces.push_back(std::move(face));
  }
  if (mesh->faces.empty())
    return warn("no face has a limit surface (boundary faces need the \"interpolateboundary\" tag), nothing drawn");

  // Constant and uniform variables as the parametric surface carries them;
  // the others the faces evaluate themselves.
  const int zero[4] = {0, 0, 0, 0};
  auto plainVars = [&](int face) {
    std::vector<PrimVar> vars = PrimVarsFromParams(params, zero, face, zero);
    std::erase_if(vars, [](const PrimVar& pv) { return pv.perCorner; });
    return std::make_shared<const std::vector<PrimVar>>(std::move(vars));
  };
  std::shared_ptr<const std::vector<PrimVar>> shared = anyUniform ? nullptr : plainVars(0);
  auto rate = std::make_shared<SubdivDiceRate>();
  for (size_t fi = 0; fi < mesh->faces.size(); ++fi) {
    const auto vars = anyUniform ? plainVars(mesh->faces[fi].index) : shared;
    for (int sub = 0; sub < mesh->faces[fi].subFaces; ++sub) {
      auto p = std::make_unique<SubdivFace>();
      p->mesh = mesh;
      p->rate = rate;
      p->face = int(fi);
      p->subFace = sub;
      p->vars = vars;
      out.push_back(std::move(p));
    }
  }
}

}  // namespace shl::reyes
