#include "renderer/reyes/primitive.h"

#include "renderer/reyes/bicubic.h"
#include "renderer/reyes/stitch.h"

#include <algorithm>
#include <cmath>

namespace shl::reyes {
namespace {

constexpr int kLattice = 8;  // cells per side of the bound / size estimate

void Put(std::vector<float>& a, int i, const DVec3& p) {
  a[size_t(i) * 3] = float(p.x), a[size_t(i) * 3 + 1] = float(p.y), a[size_t(i) * 3 + 2] = float(p.z);
}

// RIB points, vectors and normals are in object space; the shaders want
// camera space (normals keep their length: a shader normalizes).
void ToCamera(ri::ParamType type, const Xform& cameraFromObject, const Xform& objectFromCamera, float* v) {
  const DVec3 a(v[0], v[1], v[2]);
  DVec3 c;
  if (type == ri::ParamType::Point) c = cameraFromObject.Point(a);
  else if (type == ri::ParamType::Vector) c = cameraFromObject.Vector(a);
  else if (type == ri::ParamType::Normal) c = Xform::Normal(objectFromCamera, a);
  else return;
  v[0] = float(c.x), v[1] = float(c.y), v[2] = float(c.z);
}

}  // namespace

void InterpolatePrimVar(const PrimVar& pv, double u, double v, float* out) {
  const int c = pv.comps;
  const float* a = pv.values.data();
  if (pv.bezier) {
    double bu[4], bv[4];
    Bernstein3(u, bu);
    Bernstein3(v, bv);
    for (int k = 0; k < c; ++k) {
      double sum = 0;
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) sum += bu[i] * bv[j] * a[(j * 4 + i) * c + k];
      out[k] = float(sum);
    }
    return;
  }
  for (int k = 0; k < c; ++k)
    out[k] = float((1 - u) * (1 - v) * a[k] + u * (1 - v) * a[c + k] + (1 - u) * v * a[2 * c + k] +
                   u * v * a[3 * c + k]);
}

void ParametricSurface::Lattice(LatticePoints& pts) const {
  constexpr int k = kLattice;
  static_assert(LatticePoints().size() == size_t(k + 1) * (k + 1));
  EvalLattice(u0, u1, k + 1, v0, v1, k + 1, pts.data(), nullptr, nullptr);
  for (DVec3& p : pts) p = cameraFromObject.Point(p);
}

void ParametricSurface::EvalLattice(double ua, double ub, int nu, double va, double vb, int nv, DVec3* P,
                                    DVec3* dPdu, DVec3* dPdv) const {
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double u = ua + (ub - ua) * i / (nu - 1), v = va + (vb - va) * j / (nv - 1);
      const size_t at = size_t(j) * size_t(nu) + size_t(i);
      P[at] = Eval(u, v);
      if (dPdu || dPdv) {
        DVec3 du, dv;
        Derivatives(u, v, du, dv);
        if (dPdu) dPdu[at] = du;
        if (dPdv) dPdv[at] = dv;
      }
    }
}

Box ParametricSurface::CameraBound() const {
  LatticePoints pts;
  Lattice(pts);
  Box b;
  double pad = 0;
  const int k = kLattice;
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i <= k; ++i) {
      const DVec3& p = pts[size_t(j) * (k + 1) + i];
      b.Add(p);
      if (i < k && j < k) pad = std::max(pad, glm::length(pts[size_t(j + 1) * (k + 1) + i + 1] - p));
    }
  b.lo -= DVec3(pad * BoundPad()), b.hi += DVec3(pad * BoundPad());
  return b;
}

void ParametricSurface::Extents(const Camera& camera, bool raster, double* lenU, double* lenV) const {
  LatticePoints pts;
  Lattice(pts);
  if (raster)
    for (DVec3& p : pts) {
      const DVec3 r = camera.ToRaster(p);
      p = DVec3(r.x, r.y, 0);
    }
  const int k = kLattice;
  double lu = 0, lv = 0;
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i < k; ++i) {
      lu = std::max(lu, glm::length(pts[size_t(j) * (k + 1) + i + 1] - pts[size_t(j) * (k + 1) + i]));
      lv = std::max(lv, glm::length(pts[size_t(i + 1) * (k + 1) + j] - pts[size_t(i) * (k + 1) + j]));
    }
  *lenU = lu * k, *lenV = lv * k;
}

void ParametricSurface::ClampedRasterExtents(const Camera& camera, double offscreen, double* lenU, double* lenV,
                                             double* area) const {
  LatticePoints pts;
  Lattice(pts);
  const int k = kLattice;
  double lu = 0, lv = 0, a = 0;
  // Measured on the full raster (plus the filter's margin and a pixel; not
  // the crop window, so that a crop dices as the full image does):
  // points off screen, however far (a floor reaching to just in front of the
  // eye projects to 1e10 pixels), count as on its border. Then only what is
  // seen sets the rate, and a piece mostly off screen has a small area.
  const double m = camera.margin + 1.0 + offscreen;
  for (DVec3& p : pts) {
    const DVec3 r = offscreen > 0 ? camera.ToRaster(p) : camera.ToClampedRaster(p);
    p = offscreen > 0 ? DVec3(std::clamp(r.x, -m, camera.xRes + m), std::clamp(r.y, -m, camera.yRes + m), 0) : r;
  }
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i < k; ++i) {
      lu = std::max(lu, glm::length(pts[size_t(j) * (k + 1) + i + 1] - pts[size_t(j) * (k + 1) + i]));
      lv = std::max(lv, glm::length(pts[size_t(i + 1) * (k + 1) + j] - pts[size_t(i) * (k + 1) + j]));
      if (j < k) {  // the cell's projected area from its diagonals
        const DVec3 d1 = pts[size_t(j + 1) * (k + 1) + i + 1] - pts[size_t(j) * (k + 1) + i];
        const DVec3 d2 = pts[size_t(j + 1) * (k + 1) + i] - pts[size_t(j) * (k + 1) + i + 1];
        a += 0.5 * std::abs(d1.x * d2.y - d1.y * d2.x);
      }
    }
  *lenU = lu * k, *lenV = lv * k, *area = a;
}

bool ParametricSurface::SetDiceRate(const Camera& camera, double microSide, int gridSize) {
  if (RatePerPiece()) {
    // Each piece measures itself in DiceSize; fixed here is what their
    // shared edges follow (stitch.h).
    pieceRates = MakePieceRates(*this, camera, microSide, gridSize);
    return true;
  }
  double lu, lv, area;
  ClampedRasterExtents(camera, 0, &lu, &lv, &area);
  const double maxSide = std::max(1.0, std::floor(std::sqrt(double(gridSize))));
  // Micropolygons across this piece, rounded up to a multiple of 2^m where
  // m halvings bring it to at most maxSide: then each piece down to that
  // depth has a whole number.
  auto count = [&](double len) {
    const double raw = std::clamp(std::ceil(len / microSide), 1.0, 1e7);
    double pow2 = 1;
    while (raw / pow2 > maxSide) pow2 *= 2;
    return std::ceil(raw / pow2) * pow2;
  };
  const double cu = count(lu), cv = count(lv);
  // A sphere needs about pi times its projected area at one rate; refuse
  // what would shade far more than that (a piece mostly off screen is
  // refused and split, and its off-screen pieces are culled).
  if (cu * cv > 8 * area / (microSide * microSide) + 4.0 * gridSize) return false;
  rateU = cu / (u1 - u0);
  rateV = cv / (v1 - v0);
  return true;
}

void ParametricSurface::PieceCounts(double* cu, double* cv) const {
  const PieceRates& r = *pieceRates;
  double lu, lv, area;
  ClampedRasterExtents(r.camera, r.offscreen, &lu, &lv, &area);
  // Micropolygons of about ShadingRate pixels at the piece's densest
  // place, raised to a multiple of what its shared sides' polylines need.
  auto count = [&](double len, bool alongU) {
    const double own = std::clamp(std::ceil(len / r.microSide), 1.0, 1e7);
    const double multiple = EdgeMultiple(*this, r, alongU);
    return std::ceil(own / multiple) * multiple;
  };
  *cu = count(lu, true), *cv = count(lv, false);
}

bool ParametricSurface::DiceSize(int gridSize, int* nu, int* nv, bool* splitU) const {
  double cu, cv;
  if (pieceRates) {
    PieceCounts(&cu, &cv);
  } else {
    cu = std::max(1.0, std::round(rateU * (u1 - u0))), cv = std::max(1.0, std::round(rateV * (v1 - v0)));
  }
  // Pieces below 2^-30 of the parameter range dice anyway (a guard; the
  // rates above never ask for it).
  const bool tiny = u1 - u0 < 1e-9 || v1 - v0 < 1e-9;
  if (cu * cv <= gridSize || tiny) {
    const double cap = std::max(1.0, std::floor(std::sqrt(double(gridSize))));
    *nu = int(tiny ? std::min(cu, cap) : cu), *nv = int(tiny ? std::min(cv, cap) : cv);
    return true;
  }
  *splitU = cu >= cv;
  return false;
}

void ParametricSurface::Stitch(Grid& g) const {
  if (!pieceRates) return;
  StitchEdges(*this, *pieceRates, g.nu, g.nv, g.P);
  for (size_t k = 0; k < g.motionP.size(); ++k) StitchEdges(*this, *pieceRates, g.nu, g.nv, g.motionP[k], k + 1);
}

void ParametricSurface::SplitAt(bool alongU, double t, std::vector<std::unique_ptr<Primitive>>& out) const {
  for (int half = 0; half < 2; ++half) {
    std::unique_ptr<ParametricSurface> p = Clone();
    if (alongU) {
      const double cut = u0 + (u1 - u0) * t;
      (half ? p->u0 : p->u1) = cut;
    } else {
      const double cut = v0 + (v1 - v0) * t;
      (half ? p->v0 : p->v1) = cut;
    }
    out.push_back(std::move(p));
  }
}

void ParametricSurface::Split(bool alongU, std::vector<std::unique_ptr<Primitive>>& out) const {
  SplitAt(alongU, 0.5, out);
}

void ParametricSurface::SplitAtDepth(const Camera& camera, double z, std::vector<std::unique_ptr<Primitive>>& out) const {
  LatticePoints pts;
  Lattice(pts);
  const int k = kLattice;
  // Mean depth of each lattice line across u (index i) and across v (j).
  std::vector<double> alongU(size_t(k) + 1, 0.0), alongV(size_t(k) + 1, 0.0);
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i <= k; ++i) {
      const double pz = pts[size_t(j) * (k + 1) + i].z;
      alongU[size_t(i)] += pz / (k + 1), alongV[size_t(j)] += pz / (k + 1);
    }
  auto range = [](const std::vector<double>& d) {
    const auto [lo, hi] = std::minmax_element(d.begin(), d.end());
    return *hi - *lo;
  };
  const bool splitU = range(alongU) >= range(alongV);
  const std::vector<double>& d = splitU ? alongU : alongV;
  for (int i = 0; i < k; ++i) {
    const double a = d[size_t(i)] - z, b = d[size_t(i) + 1] - z;
    if ((a < 0) == (b < 0)) continue;
    // Cut where the line's mean depth crosses z; slivers below 1e-6 of the
    // range would only waste splits.
    const double t = std::clamp((i + a / (a - b)) / k, 1e-6, 1 - 1e-6);
    SplitAt(splitU, t, out);
    return;
  }
  double lu, lv;
  Extents(camera, false, &lu, &lv);
  Split(lu >= lv, out);
}

void ParametricSurface::Derivatives(double u, double v, DVec3& dPdu, DVec3& dPdv) const {
  constexpr double h = 1e-5;
  const double ua = std::max(0.0, u - h), ub = std::min(1.0, u + h);
  const double va = std::max(0.0, v - h), vb = std::min(1.0, v + h);
  dPdu = (Eval(ub, v) - Eval(ua, v)) / (ub - ua);
  dPdv = (Eval(u, vb) - Eval(u, va)) / (vb - va);
}

void ParametricSurface::Dice(int nu, int nv, const Camera& camera, Grid& g) const {
  g.Resize(nu, nv);
  g.attributes = attributes.get();
  // The shaders' u and v: this surface's parameters mapped onto its part of
  // a larger surface (shownU0..shownU1); derivatives follow.
  const double su = shownU1 - shownU0, sv = shownV1 - shownV0;
  g.du = float((u1 - u0) / (nu - 1) * su);
  g.dv = float((v1 - v0) / (nv - 1) * sv);
  const Xform objectFromCamera = cameraFromObject.Inverse();
  // dPdu x dPdv in camera space (left-handed) is the "lh" normal; a mirroring
  // transformation makes the current space right-handed, which "outside"
  // follows.
  const bool mirrored = !attributes->absoluteOrientation && cameraFromObject.Det3() < 0;
  const bool flip = mirrored != attributes->reverseOrientation;
  const Attributes& at = *attributes;
  const PrimVar* userN = nullptr;
  const PrimVar *userS = nullptr, *userT = nullptr, *userST = nullptr;
  if (vars)
    for (const PrimVar& pv : *vars) {
      if (pv.name == "N" && pv.comps == 3) userN = &pv;
      if (pv.name == "s" && pv.comps == 1) userS = &pv;
      if (pv.name == "t" && pv.comps == 1) userT = &pv;
      if (pv.name == "st" && pv.comps == 2) userST = &pv;
    }
  // The object-space points and derivatives, all at once (EvalLattice).
  thread_local std::vector<DVec3> objP, objDu, objDv;
  const size_t n = size_t(nu) * size_t(nv);
  objP.resize(n), objDu.resize(n), objDv.resize(n);
  EvalLattice(u0, u1, nu, v0, v1, nv, objP.data(), objDu.data(), objDv.data());
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int idx = j * nu + i;
      const double u = u0 + (u1 - u0) * i / (nu - 1), v = v0 + (v1 - v0) * j / (nv - 1);
      const DVec3 P = cameraFromObject.Point(objP[size_t(idx)]);
      const DVec3 du = cameraFromObject.Vector(objDu[size_t(idx)]), dv = cameraFromObject.Vector(objDv[size_t(idx)]);
      DVec3 ng = glm::cross(du, dv);
      if (glm::length(ng) <= 1e-12 * (glm::dot(du, du) + glm::dot(dv, dv)) || glm::length(ng) == 0) {
        // A pole or a collapsed edge: take the normal just inside.
        DVec3 du2, dv2;
        Derivatives(u < 0.5 ? u + 1e-3 : u - 1e-3, v < 0.5 ? v + 1e-3 : v - 1e-3, du2, dv2);
        ng = glm::cross(cameraFromObject.Vector(du2), cameraFromObject.Vector(dv2));
      }
      const double len = glm::length(ng);
      if (len > 0) ng /= len;
      if (flip) ng = -ng;
      Put(g.P, idx, P);
      Put(g.dPdu, idx, du / su);
      Put(g.dPdv, idx, dv / sv);
      Put(g.Ng, idx, ng);
      DVec3 n = ng;
      if (userN) {
        float nn[3];
        if (userN->perCorner) InterpolatePrimVar(*userN, u, v, nn);
        else std::copy(userN->values.begin(), userN->values.begin() + 3, nn);
        n = Xform::Normal(objectFromCamera, DVec3(nn[0], nn[1], nn[2]));
        if (glm::length(n) > 0) n = glm::normalize(n);
      }
      Put(g.N, idx, n);
      Put(g.I, idx, camera.perspective ? P : DVec3(0, 0, P.z));
      const double us = shownU0 + su * u, vs = shownV0 + sv * v;
      g.u[size_t(idx)] = float(us), g.v[size_t(idx)] = float(vs);
      // s, t: TextureCoordinates over (u, v) unless the primitive gives them.
      const float* tc = at.textureCoords;
      float s = float((1 - us) * (1 - vs) * tc[0] + us * (1 - vs) * tc[2] + (1 - us) * vs * tc[4] + us * vs * tc[6]);
      float t = float((1 - us) * (1 - vs) * tc[1] + us * (1 - vs) * tc[3] + (1 - us) * vs * tc[5] + us * vs * tc[7]);
      float st[2];
      if (userST) {
        if (userST->perCorner) InterpolatePrimVar(*userST, u, v, st);
        else st[0] = userST->values[0], st[1] = userST->values[1];
        s = st[0], t = st[1];
      }
      if (userS) {
        if (userS->perCorner) InterpolatePrimVar(*userS, u, v, &s);
        else s = userS->values[0];
      }
      if (userT) {
        if (userT->perCorner) InterpolatePrimVar(*userT, u, v, &t);
        else t = userT->values[0];
      }
      g.s[size_t(idx)] = s, g.t[size_t(idx)] = t;
      for (int k = 0; k < 3; ++k) {
        g.Cs[size_t(idx) * 3 + k] = at.color[k];
        g.Os[size_t(idx) * 3 + k] = at.opacity[k];
      }
    }
  if (!vars) return;
  // Cs, Os and every other variable.
  for (const PrimVar& pv : *vars) {
    if (pv.name == "N" || pv.name == "s" || pv.name == "t" || pv.name == "st") continue;
    std::vector<float>* dst = nullptr;
    if ((pv.name == "Cs" || pv.name == "Os") && pv.comps == 3) dst = pv.name == "Cs" ? &g.Cs : &g.Os;
    const bool spatial = pv.comps == 3 && (pv.type == ri::ParamType::Point || pv.type == ri::ParamType::Vector ||
                                          pv.type == ri::ParamType::Normal);
    if (!dst && !pv.perCorner) {
      g.vars.push_back(GridVar{pv.name, pv.comps, false, pv.values});
      if (spatial) ToCamera(pv.type, cameraFromObject, objectFromCamera, g.vars.back().values.data());
      continue;
    }
    GridVar gv{pv.name, pv.comps, true, {}};
    if (!dst) gv.values.assign(size_t(g.Size()) * pv.comps, 0.f);
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const size_t idx = size_t(j) * nu + i;
        float* out = dst ? dst->data() + idx * 3 : gv.values.data() + idx * pv.comps;
        if (pv.perCorner) InterpolatePrimVar(pv, u0 + (u1 - u0) * i / (nu - 1), v0 + (v1 - v0) * j / (nv - 1), out);
        else std::copy(pv.values.begin(), pv.values.begin() + pv.comps, out);
        if (spatial && !dst) ToCamera(pv.type, cameraFromObject, objectFromCamera, out);
      }
    if (!dst) g.vars.push_back(std::move(gv));
  }
}

std::vector<PrimVar> PrimVarsFromParams(const ri::ParamList& params, const int corners[4], int uniformIndex,
                                        const int faceVaryingCorners[4]) {
  std::vector<PrimVar> out;
  for (const ri::Param& p : params) {
    if (p.name == "P" || p.name == "Pw" || p.name == "Pz" || p.floats.empty()) continue;
    if (ri::IsStringType(p.decl.type) || ri::IsIntType(p.decl.type)) continue;
    PrimVar pv;
    pv.name = p.name;
    pv.type = p.decl.type;
    pv.comps = p.decl.ValuesPerElement();
    const size_t c = size_t(pv.comps);
    switch (p.decl.storage) {
      case ri::StorageClass::Constant:
        pv.values.assign(p.floats.begin(), p.floats.begin() + long(c));
        break;
      case ri::StorageClass::Uniform:
        if ((size_t(uniformIndex) + 1) * c > p.floats.size()) continue;
        pv.values.assign(p.floats.begin() + long(uniformIndex * c), p.floats.begin() + long((uniformIndex + 1) * c));
        break;
      default: {
        const bool fv = p.decl.storage == ri::StorageClass::FaceVarying || p.decl.storage == ri::StorageClass::FaceVertex;
        const int* idx = fv ? faceVaryingCorners : corners;
        pv.perCorner = true;
        bool ok = true;
        for (int k = 0; k < 4; ++k) {
          if ((size_t(idx[k]) + 1) * c > p.floats.size()) ok = false;
          else pv.values.insert(pv.values.end(), p.floats.begin() + long(idx[k] * c), p.floats.begin() + long((idx[k] + 1) * c));
        }
        if (!ok) continue;
      }
    }
    out.push_back(std::move(pv));
  }
  return out;
}

}  // namespace shl::reyes
