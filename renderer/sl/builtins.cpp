// The built-in function table: signatures and grid implementations.
#include "renderer/sl/builtins.h"
#include "renderer/sl/gatherlanes.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <regex>

#include "renderer/sl/bake3d.h"
#include "renderer/sl/message.h"
#include "renderer/sl/services.h"
#include "renderer/sl/texturing.h"
#include "renderer/sl/vmstate.h"
#include "util/random.h"

namespace shl::sl {
namespace {

BaseType FromCode(char c) {
  switch (c) {
    case 'f': return BaseType::Float;
    case 's': return BaseType::String;
    case 'c': return BaseType::Color;
    case 'p': return BaseType::Point;
    case 'v': return BaseType::Vector;
    case 'n': return BaseType::Normal;
    case 'm': return BaseType::Matrix;
    default: return BaseType::Void;
  }
}

// Runs F(args, i) for every point the result needs.
template <auto F>
void PerPoint(CallContext& c, ArgRef* a, int) {
  ForPoints(c, a[0], [&](int i) { F(a, i); });
}

class Table {
 public:
  // sig: "ret name(params)" with type codes f s c p v n m, 'T' = every triple
  // type, 'x' = void, '&' before a code = output, '[' before a code = array.
  void Add(const char* ret, const char* name, const char* params, unsigned flags, BuiltinFn fn) {
    std::string r = ret, p = params;
    bool anyT = r.find('T') != std::string::npos || p.find('T') != std::string::npos;
    if (!anyT) return AddOne(r, name, p, flags, fn);
    for (char t : {'c', 'p', 'v', 'n'}) {
      std::string r2 = r, p2 = p;
      std::replace(r2.begin(), r2.end(), 'T', t);
      std::replace(p2.begin(), p2.end(), 'T', t);
      AddOne(r2, name, p2, flags, fn);
    }
  }
  std::vector<Builtin> list;

 private:
  void AddOne(const std::string& ret, const char* name, const std::string& params, unsigned flags,
              BuiltinFn fn) {
    Builtin b;
    b.name = name;
    b.ret = FromCode(ret[0]);
    b.flags = flags;
    b.fn = fn;
    bool out = false, arr = false;
    std::string codes;
    for (char c : params) {
      if (c == '&') { out = true; continue; }
      if (c == '[') { arr = true; continue; }
      b.params.push_back(FromCode(c));
      b.outputs.push_back(out);
      b.arrays.push_back(arr);
      codes += arr ? std::string("[") + c : std::string(1, c);
      if (out) codes.insert(codes.size() - 1, "&");
      out = arr = false;
    }
    b.key = b.name + "(" + codes + ")" + ret[0];
    list.push_back(std::move(b));
  }
};

inline float Clamp(float x, float lo, float hi) { return std::min(std::max(x, lo), hi); }
inline float SmoothStep(float e0, float e1, float x) {
  if (x <= e0) return 0;
  if (x >= e1) return 1;
  float t = (x - e0) / (e1 - e0);
  return t * t * (3 - 2 * t);
}
inline Vec3 Normalize(const Vec3& v) {
  float l = glm::length(v);
  return l > 0 ? v / l : Vec3(0);
}
// --- gather6: varying triples in one SIMD loop (gatherlanes.h: a gather
// body normalises every sample's direction), others point by point.
void NormalizeBuiltin(CallContext& c, ArgRef* a, int) {
  if (a[0].varying && a[1].varying && a[0].stride == 3 && a[1].stride == 3 && a[0].f != a[1].f)
    return NormalizeLanes(a[1].f, a[0].f, c.mask, size_t(c.n));
  ForPoints(c, a[0], [&](int i) { SetT(a[0], i, Normalize(GetT(a[1], i))); });
}
Vec3 Reflect(const Vec3& I, const Vec3& N) { return I - 2.f * glm::dot(N, I) * N; }
Vec3 Refract(const Vec3& I, const Vec3& N, float eta) {
  float IdotN = glm::dot(I, N);
  float k = 1 - eta * eta * (1 - IdotN * IdotN);
  return k < 0 ? Vec3(0) : eta * I - (eta * IdotN + std::sqrt(k)) * N;
}
// Fresnel reflection and transmission coefficients for a dielectric (RISpec
// 15.2): I incident, N normal (facing I), eta = ratio of indices.
void Fresnel(const Vec3& I, const Vec3& N, float eta, float& kr, float& kt, Vec3& R, Vec3& T) {
  Vec3 In = Normalize(I), Nn = Normalize(N);
  float c = -glm::dot(In, Nn);
  float g2 = 1.f / (eta * eta) - 1 + c * c;
  R = Reflect(In, Nn);
  T = Refract(In, Nn, eta);
  if (g2 < 0) {
    kr = 1, kt = 0;  // total internal reflection
    return;
  }
  float g = std::sqrt(g2);
  float a = (g - c) / (g + c), b = (c * (g + c) - 1) / (c * (g - c) + 1);
  kr = 0.5f * a * a * (1 + b * b);
  kr = Clamp(kr, 0, 1);
  kt = 1 - kr;
}
// The highlight exponent of specular() and specularbrdf(): 8 / roughness.
// RISpec's formula reads 1 / roughness, but PRMan's highlights are that much
// tighter, and BMRT ("prmanspecular") and Aqsis use 8 / roughness to match
// it, so scenes written for those renderers look as their authors saw them.
float SpecularExponent(float roughness) { return 8.f / std::max(roughness, 1e-6f); }
float SpecularBrdf(const Vec3& L, const Vec3& N, const Vec3& V, float roughness) {
  Vec3 H = Normalize(Normalize(L) + V);
  return std::pow(std::max(0.f, glm::dot(N, H)), SpecularExponent(roughness));
}
float Mod(float a, float b) {
  if (b == 0) return 0;
  float r = std::fmod(a, b);
  return r < 0 ? r + b : r;
}
float CellNoise3(const Vec3& p, uint32_t salt) {
  uint32_t h = HashInts(FloorToInt(p.x), FloorToInt(p.y), FloorToInt(p.z), int32_t(salt));
  return float(h >> 8) / float(1 << 24);
}
// The 1-4 argument domains of noise() and cellnoise(): (float), (float,
// float), (point), (point, float), as a point and a fourth coordinate. The
// constants are the fixed coordinates the float forms have always used
// (they floor to 0, so cellnoise cells are those of the given arguments).
enum class NoiseArgs { F, FF, P, PF };
template <NoiseArgs A>
void NoiseDomain(const ArgRef* a, int i, Vec3& p, float& w) {
  if constexpr (A == NoiseArgs::F) p = Vec3(GetF(a[1], i), 0.31f, 0.17f), w = 0.73f;
  else if constexpr (A == NoiseArgs::FF) p = Vec3(GetF(a[1], i), GetF(a[2], i), 0.37f), w = 0.29f;
  else if constexpr (A == NoiseArgs::P) p = GetT(a[1], i), w = 0.29f;
  else p = GetT(a[1], i), w = GetF(a[2], i);
}
// Offsets that decorrelate the components of a triple-valued noise.
const Vec3 kNoiseOffset1(31.4f, 17.3f, 9.1f), kNoiseOffset2(11.7f, 23.9f, 5.3f);

// Cell noise over four integer coordinates: constant inside each cell.
float CellNoise4(const Vec3& p, float w, uint32_t salt) {
  const uint32_t cell = HashInts(FloorToInt(w), int32_t(salt), 0x2545, 0x7f4a);
  const uint32_t h = HashInts(FloorToInt(p.x), FloorToInt(p.y), FloorToInt(p.z), int32_t(cell >> 1));
  return float(h >> 8) / float(1 << 24);
}

// noise() (kCell false) or cellnoise() over one of the domains, float or triple.
template <NoiseArgs A, bool kTriple, bool kCell>
void NoiseOf(CallContext& c, ArgRef* a, int) {
  ForPoints(c, a[0], [&](int i) {
    Vec3 p;
    float w;
    NoiseDomain<A>(a, i, p, w);
    if constexpr (kCell && kTriple) SetT(a[0], i, Vec3(CellNoise4(p, w, 13), CellNoise4(p, w, 14), CellNoise4(p, w, 15)));
    else if constexpr (kCell) SetF(a[0], i, CellNoise4(p, w, 12));
    else if constexpr (kTriple) SetT(a[0], i, Vec3(Noise4(p, w), Noise4(p + kNoiseOffset1, w), Noise4(p - kNoiseOffset2, w)));
    else SetF(a[0], i, Noise4(p, w));
  });
}

float PeriodicNoise(const Vec3& p, const Vec3& period) {
  // Tiles the noise by blending the period-shifted copies (exact periodicity
  // at the blend's ends; continuous everywhere).
  Vec3 q = p;
  float w[3];
  for (int k = 0; k < 3; ++k) {
    if (period[k] <= 0) { w[k] = 0; continue; }
    q[k] = Mod(p[k], period[k]);
    w[k] = q[k] / period[k];
  }
  float acc = 0;
  for (int m = 0; m < 8; ++m) {
    Vec3 s = q;
    float wt = 1;
    for (int k = 0; k < 3; ++k) {
      bool shift = (m >> k) & 1;
      if (period[k] <= 0) {
        if (shift) wt = 0;
        continue;
      }
      if (shift) s[k] -= period[k];
      wt *= shift ? w[k] : 1 - w[k];
    }
    if (wt > 0) acc += wt * Noise3(s);
  }
  return acc;
}

// ---- functions that need the running shader -------------------------------

bool Space(CallContext& c, const std::string& name, Matrix16& toCurrent) {
  if (name == "current" || name.empty()) {
    toCurrent = Matrix16{};
    return true;
  }
  if (!c.state || !c.state->SpaceMatrix(name, toCurrent)) {
    c.error = "unknown coordinate system '" + name + "'";
    return false;
  }
  return true;
}
// Matrix from space `from` to space `to`.
bool SpaceToSpace(CallContext& c, const std::string& from, const std::string& to, Matrix16& m) {
  Matrix16 a, b, binv;
  if (!Space(c, from, a) || !Space(c, to, b)) return false;
  if (!MatInverse(b, binv)) {
    c.error = "coordinate system '" + to + "' is singular";
    return false;
  }
  m = MatMul(a, binv);
  return true;
}

enum class XKind { Point, Vector, Normal };
Vec3 ApplyX(XKind k, const Matrix16& m, const Matrix16& inv, const Vec3& v) {
  return k == XKind::Point ? TransformPoint(m, v) : k == XKind::Vector ? TransformVector(m, v)
                                                                      : TransformNormal(inv, v);
}
void ApplyToArg(CallContext& c, XKind k, const Matrix16& m, ArgRef* a, int src) {
  Matrix16 inv;
  if (k == XKind::Normal && !MatInverse(m, inv)) {
    c.error = "transform matrix is singular";
    return;
  }
  ForPoints(c, a[0], [&](int i) { SetT(a[0], i, ApplyX(k, m, inv, GetT(a[src], i))); });
}
// transform(to, p): from current to `to`.
template <XKind K>
void XTo(CallContext& c, ArgRef* a, int) {
  Matrix16 m;
  if (SpaceToSpace(c, "current", a[1].s[0], m)) ApplyToArg(c, K, m, a, 2);
}
template <XKind K>
void XFromTo(CallContext& c, ArgRef* a, int) {
  Matrix16 m;
  if (SpaceToSpace(c, a[1].s[0], a[2].s[0], m)) ApplyToArg(c, K, m, a, 3);
}
template <XKind K>
void XMatrix(CallContext& c, ArgRef* a, int) {
  if (a[1].varying) {
    Matrix16 inv;
    ForPoints(c, a[0], [&](int i) {
      Matrix16 m = GetM(a[1], i);
      if (K == XKind::Normal) MatInverse(m, inv);
      SetT(a[0], i, ApplyX(K, m, inv, GetT(a[2], i)));
    });
  } else {
    ApplyToArg(c, K, GetM(a[1], 0), a, 2);
  }
}
template <XKind K>
void XFromMatrix(CallContext& c, ArgRef* a, int) {
  // transform("from", m, p): p from `from` to current, then by m.
  Matrix16 s;
  if (!Space(c, a[1].s[0], s)) return;
  Matrix16 m = MatMul(s, GetM(a[2], 0));
  ApplyToArg(c, K, m, a, 3);
}
void CTransformTo(CallContext& c, ArgRef* a, int) {
  std::string to = a[1].s[0];
  Vec3 probe;
  if (!ColorFromRgb(to, Vec3(0), probe)) {
    c.error = "unknown colour space '" + to + "'";
    return;
  }
  ForPoints(c, a[0], [&](int i) {
    Vec3 r;
    ColorFromRgb(to, GetT(a[2], i), r);
    SetT(a[0], i, r);
  });
}
void CTransformFromTo(CallContext& c, ArgRef* a, int) {
  std::string from = a[1].s[0], to = a[2].s[0];
  Vec3 probe;
  if (!ColorToRgb(from, Vec3(0), probe) || !ColorFromRgb(to, Vec3(0), probe)) {
    c.error = "unknown colour space '" + (ColorToRgb(from, Vec3(0), probe) ? to : from) + "'";
    return;
  }
  ForPoints(c, a[0], [&](int i) {
    Vec3 rgb, r;
    ColorToRgb(from, GetT(a[3], i), rgb);
    ColorFromRgb(to, rgb, r);
    SetT(a[0], i, r);
  });
}
void SpaceMatrixFn(CallContext& c, ArgRef* a, int) {
  // matrix "space" 1 -> the matrix from space to current (used by casts).
  Matrix16 m;
  if (!Space(c, a[1].s[0], m)) return;
  SetM(a[0], 0, m);
}
void MatrixFromTo(CallContext& c, ArgRef* a, int) {
  Matrix16 m;
  if (SpaceToSpace(c, a[1].s[0], a[2].s[0], m)) SetM(a[0], 0, m);
}

// Grid differences (DiffU/DiffV) are in services.cpp. The globals du and dv
// are found once per call (by name: a search per point cost more than the
// differences themselves).
template <bool U>
void DerivFn(CallContext& c, ArgRef* a, int) {
  int comps = Components(a[1].type);
  const ArgRef delta = GlobalArg(c, U ? "du" : "dv");
  ForPoints(c, a[0], [&](int i) {
    float d = GetF(delta, i);
    const GridNeighbours grid(c, i);
    for (int k = 0; k < comps; ++k) {
      float diff = U ? grid.U(a[1], i, k) : grid.V(a[1], i, k);
      a[0].f[size_t(i) * a[0].stride + k] = d != 0 ? diff / d : 0;
    }
  });
}
void DerivGeneral(CallContext& c, ArgRef* a, int) {
  // Deriv(num, den) = Du(num)/Du(den) + Dv(num)/Dv(den)
  int comps = Components(a[1].type);
  ForPoints(c, a[0], [&](int i) {
    float du = DiffU(c, a[2], i, 0), dv = DiffV(c, a[2], i, 0);
    for (int k = 0; k < comps; ++k) {
      float r = 0;
      if (du != 0) r += DiffU(c, a[1], i, k) / du;
      if (dv != 0) r += DiffV(c, a[1], i, k) / dv;
      a[0].f[size_t(i) * a[0].stride + k] = r;
    }
  });
}
void CalculateNormal(CallContext& c, ArgRef* a, int) {
  const ArgRef duArg = GlobalArg(c, "du"), dvArg = GlobalArg(c, "dv");
  const bool flip = c.state && c.state->flipCalculatedNormals;
  ForPoints(c, a[0], [&](int i) {
    float du = GetF(duArg, i), dv = GetF(dvArg, i);
    const GridNeighbours grid(c, i);
    Vec3 pu = grid.UT(a[1], i), pv = grid.VT(a[1], i);
    // A difference that collapses (a sphere's pole, where a row is one
    // point; below 1% of the other) is taken from the neighbouring row or column.
    const float lu = glm::length(pu), lv = glm::length(pv);
    if (c.uSize > 1 && c.vSize > 1 && lu < 1e-2f * lv)
      pu = DiffUT(c, a[1], i + grid.vStep);
    else if (c.uSize > 1 && c.vSize > 1 && lv < 1e-2f * lu)
      pv = DiffVT(c, a[1], i + grid.uStep);
    if (du != 0) pu /= du;
    if (dv != 0) pv /= dv;
    SetT(a[0], i, flip ? glm::cross(pv, pu) : glm::cross(pu, pv));
  });
}
void Area(CallContext& c, ArgRef* a, int) {
  ForPoints(c, a[0], [&](int i) {
    SetF(a[0], i, glm::length(glm::cross(DiffUT(c, a[1], i), DiffVT(c, a[1], i))));
  });
}

// Light loops of diffuse/specular/phong/ambient: asks the host for the lights
// at P once, then sums per point in C++.
// The lights at P for the current mask, from the host or the per-run cache.
// normal: the call's normal argument (the lights' Ns), null for ambient().
const std::vector<LightSample>* LightsAt(CallContext& c, const ArgRef* normal) {
  RegData* P = c.state->Global("P");
  auto& cache = c.state->lightCache;
  const size_t n = size_t(c.n);
  bool sameMask = c.mask ? (cache.mask.size() == n && std::equal(cache.mask.begin(), cache.mask.end(), c.mask))
                         : cache.mask.empty();
  // The normal the lights were asked about, as they saw it (n points),
  // compared where it is (a copy per call cost an allocation per grid).
  const bool hasNormal = normal && normal->f;
  auto sameNormal = [&] {
    if (!hasNormal) return cache.N.empty();
    if (cache.N.size() != n * 3) return false;
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k)
        if (cache.N[i * 3 + size_t(k)] != normal->f[i * size_t(normal->stride) + size_t(k)]) return false;
    return true;
  };
  const bool ambientOnly = normal == nullptr;
  if (cache.valid && sameMask && P && cache.P == P->f && cache.ambientOnly == ambientOnly && sameNormal())
    return &cache.lights;
  std::vector<float>& ns = cache.N;  // the query's normal, kept as the cache's
  if (hasNormal) {
    ns.resize(n * 3);
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) ns[i * 3 + size_t(k)] = normal->f[i * size_t(normal->stride) + size_t(k)];
  } else {
    ns.clear();
  }
  IlluminanceQuery q;
  q.n = c.n;
  q.P = P ? P->f.data() : nullptr;
  q.pointStride = P && P->varying ? 3 : 0;
  if (!ns.empty()) q.N = ns.data(), q.normalStride = 3;
  else if (const RegData* N = c.state->Global("N")) q.N = N->f.data(), q.normalStride = N->varying ? 3 : 0;
  q.mask = c.mask;
  q.shader = c.state->self;
  q.ambientOnly = ambientOnly;
  Status s = c.host->Illuminance(q, cache.lights);
  if (!s.ok()) {
    cache.valid = false;
    c.error = s.message();
    return nullptr;
  }
  cache.valid = P != nullptr;
  cache.ambientOnly = ambientOnly;
  if (P) cache.P = P->f;
  if (c.mask) cache.mask.assign(c.mask, c.mask + n);
  else cache.mask.clear();
  return &cache.lights;
}

// Light loops of diffuse/specular/phong/ambient: sums per point in C++ over
// the lights the host returns for P.
// A light's float output parameter `name` (__nondiffuse, __nonspecular) at
// point i, or 0 when the light has none.
// The light's float parameter `name`, or null (found once per light and call,
// not per point).
const ParamValue* LightFlagParam(const LightSample& l, const char* name) {
  for (const ParamValue& v : l.params)
    if (v.name == name && v.type == BaseType::Float && !v.f.empty()) return &v;
  return nullptr;
}
float LightFlag(const ParamValue* v, int i) {
  return v ? v->f[v->varying && size_t(i) < v->f.size() ? size_t(i) : 0] : 0.f;
}

// skip names the light flag that takes a light out of this sum
// (diffuse(): __nondiffuse, specular()/phong(): __nonspecular): its
// contribution is scaled by 1 - flag, so 1 leaves it out.
template <typename F>
void ForLights(CallContext& c, ArgRef* a, bool ambient, F&& f, const char* skip = nullptr) {
  ForPoints(c, a[0], [&](int i) { SetT(a[0], i, Vec3(0)); });
  if (!c.state) return;
  const std::vector<LightSample>* lights = LightsAt(c, ambient ? nullptr : &a[1]);
  if (!lights) return;
  for (const LightSample& l : *lights) {
    bool isAmbient = l.L.empty();
    if (isAmbient != ambient) continue;
    const ParamValue* flag = skip ? LightFlagParam(l, skip) : nullptr;
    ForPoints(c, a[0], [&](int i) {
      if (!l.valid.empty() && !l.valid[size_t(i)]) return;
      Vec3 cl(l.Cl[size_t(i) * 3], l.Cl[size_t(i) * 3 + 1], l.Cl[size_t(i) * 3 + 2]);
      if (isAmbient) {
        SetT(a[0], i, GetT(a[0], i) + cl);
        return;
      }
      const float keep = skip ? 1 - LightFlag(flag, i) : 1.f;
      if (keep == 0) return;
      Vec3 L(l.L[size_t(i) * 3], l.L[size_t(i) * 3 + 1], l.L[size_t(i) * 3 + 2]);
      SetT(a[0], i, GetT(a[0], i) + keep * f(i, Normalize(L), cl));
    });
  }
}
void Ambient(CallContext& c, ArgRef* a, int) {
  ForLights(c, a, true, [](int, const Vec3&, const Vec3& cl) { return cl; });
}
// Unit vectors of a triple argument for the points the result needs (so the
// per-light loops below do not normalise again for every light).
const std::vector<Vec3>& Normalized(const CallContext& c, const ArgRef& result, const ArgRef& v,
                                    std::vector<Vec3>& out) {
  out.resize(size_t(c.n));
  ForPoints(c, result, [&](int i) { out[size_t(i)] = Normalize(GetT(v, v.varying ? i : 0)); });
  return out;
}
void Diffuse(CallContext& c, ArgRef* a, int) {
  std::vector<Vec3> nb;
  const auto& N = Normalized(c, a[0], a[1], nb);
  ForLights(c, a, false, [&](int i, const Vec3& L, const Vec3& cl) {
    float d = glm::dot(N[size_t(i)], L);
    return d > 0 ? cl * d : Vec3(0);
  }, "__nondiffuse");
}
void Specular(CallContext& c, ArgRef* a, int) {
  std::vector<Vec3> nb, vb;
  const auto& N = Normalized(c, a[0], a[1], nb);
  const auto& V = Normalized(c, a[0], a[2], vb);
  ForLights(c, a, false, [&](int i, const Vec3& L, const Vec3& cl) {
    const Vec3& n = N[size_t(i)];
    if (glm::dot(n, L) <= 0) return Vec3(0);
    Vec3 H = Normalize(L + V[size_t(i)]);
    return cl * std::pow(std::max(0.f, glm::dot(n, H)), SpecularExponent(GetF(a[3], i)));
  }, "__nonspecular");
}
void Phong(CallContext& c, ArgRef* a, int) {
  std::vector<Vec3> nb, vb;
  const auto& N = Normalized(c, a[0], a[1], nb);
  const auto& V = Normalized(c, a[0], a[2], vb);
  ForLights(c, a, false, [&](int i, const Vec3& L, const Vec3& cl) {
    const Vec3& n = N[size_t(i)];
    if (glm::dot(n, L) <= 0) return Vec3(0);
    Vec3 R = Reflect(-V[size_t(i)], n);
    return cl * std::pow(std::max(0.f, glm::dot(R, L)), GetF(a[3], i));
  }, "__nonspecular");
}

// Strings: format/printf with %f %d %s %c %p %m %%.
std::string FormatAt(const ArgRef* a, int count, int first, int i) {
  std::string fmt = a[first].s[0], out;
  int next = first + 1;
  char buf[64];
  for (size_t k = 0; k < fmt.size(); ++k) {
    if (fmt[k] != '%' || k + 1 >= fmt.size()) {
      out += fmt[k];
      continue;
    }
    // Skip flags/width/precision so "%.3f" works.
    size_t j = k + 1;
    while (j < fmt.size() && std::strchr("-+ #0123456789.", fmt[j])) ++j;
    if (j >= fmt.size()) break;
    std::string spec = fmt.substr(k, j - k);
    char conv = fmt[j];
    k = j;
    if (conv == '%') {
      out += '%';
      continue;
    }
    if (next >= count) {
      out += "<missing>";
      continue;
    }
    const ArgRef& v = a[next++];
    int p = v.varying ? i : 0;
    if (v.type == BaseType::String) {
      out += v.s[0];
    } else if (v.type == BaseType::Float) {
      std::snprintf(buf, sizeof buf, (spec + (conv == 'd' ? "g" : "f")).c_str(), GetF(v, p));
      if (conv == 'd') std::snprintf(buf, sizeof buf, "%d", FloorToInt(std::trunc(GetF(v, p))));
      out += buf;
    } else {
      int comps = Components(v.type);
      out += comps == 16 ? "[" : "[";
      for (int q = 0; q < comps; ++q) {
        std::snprintf(buf, sizeof buf, "%g", v.f[size_t(p) * v.stride + q]);
        out += (q ? " " : "") + std::string(buf);
      }
      out += "]";
    }
  }
  return out;
}
void Format(CallContext& c, ArgRef* a, int count) {
  a[0].s[0] = FormatAt(a, count, 1, 0);
}
void Printf(CallContext& c, ArgRef* a, int count) {
  bool varying = false;
  for (int k = 1; k < count; ++k) varying = varying || a[k].varying;
  ArgRef probe;
  probe.varying = varying;
  ForPoints(c, probe, [&](int i) {
    Report(Severity::Info, {}, FormatAt(a, count, 1, i));
  });
}
void Concat(CallContext& c, ArgRef* a, int count) {
  std::string s;
  for (int k = 1; k < count; ++k) s += a[k].s[0];
  a[0].s[0] = s;
}
void Match(CallContext& c, ArgRef* a, int) {
  try {
    std::regex re(a[1].s[0], std::regex::extended);
    SetF(a[0], 0, std::regex_search(a[2].s[0], re) ? 1.f : 0.f);
  } catch (const std::regex_error&) {
    c.error = "match: bad regular expression '" + a[1].s[0] + "'";
  }
}

void ArrayLength(CallContext& c, ArgRef* a, int) {
  ForPoints(c, a[0], [&](int i) { SetF(a[0], i, float(std::max(a[1].len, 0))); });
}

// random(): each value comes from the grid's seed (Shader::SetRandomSeed),
// the shading point and how many random() calls that point has made in this
// Run, so a grid shades the same however threads are scheduled and a point's
// values do not depend on its neighbours. A uniform result is one value per
// grid (its own counter, "point" -1).
void Random(CallContext& c, ArgRef* a, int) {
  int comps = Components(a[0].type);
  if (!c.state) {
    for (int k = 0; k < comps; ++k) a[0].f[k] = 0.5f;  // not foldable; kept defined
    return;
  }
  Shader::State& st = *c.state;
  if (st.randomCalls.size() != size_t(st.n)) st.randomCalls.assign(size_t(st.n), 0);
  ForPoints(c, a[0], [&](int i) {
    const bool uniform = !a[0].varying;
    uint32_t& calls = uniform ? st.uniformRandomCalls : st.randomCalls[size_t(i)];
    const uint64_t point = uniform ? 0xffffffffull : uint64_t(uint32_t(i));
    SplitMix64 rng{st.randomSeed ^ SplitMix64{(point << 32) | calls++}.Next()};
    for (int k = 0; k < comps; ++k) a[0].f[size_t(i) * a[0].stride + k] = rng.UniformFloat();
  });
}

// Services the renderer provides (ray tracing, point clouds, textures):
// positional values and ("name", value) options are passed on to the host.
void Service(CallContext& c, ArgRef* a, int count, const std::string& name, int fixed) {
  std::vector<NamedArg> args, options;
  auto toNamed = [](const ArgRef& r) {
    NamedArg x;
    x.type = r.type;
    x.varying = r.varying;
    x.f = r.f;
    x.s = r.s;
    x.out = r.f;
    x.comps = Components(r.type);
    return x;
  };
  for (int k = 1; k <= fixed && k < count; ++k) args.push_back(toNamed(a[k]));
  for (int k = fixed + 1; k + 1 < count; k += 2) {
    NamedArg x = toNamed(a[k + 1]);
    x.name = a[k].s ? a[k].s[0] : "";
    options.push_back(x);
  }
  if (!c.state) {
    c.error = name + ": not available";
    return;
  }
  Status s = c.host->Service(name, c.n, c.mask, args, options, a[0].f);
  if (!s.ok()) c.error = s.message();
}
// The function name is needed at run time: one instantiation per service.
#define SHL_SERVICE(fname, fixed)                                              \
  void Service_##fname(CallContext& c, ArgRef* a, int count) {                 \
    Service(c, a, count, #fname, fixed);                                       \
  }
SHL_SERVICE(occlusion, 3)
SHL_SERVICE(trace, 2)
SHL_SERVICE(transmission, 2)
SHL_SERVICE(indirectdiffuse, 3)
#undef SHL_SERVICE

// shadow("raytrace", P, ...): PRMan's ray-traced shadows go to the host as
// the service "shadow" (P positional, the light shader's L as the option
// "__L", 3 floats per point back: the occluded fraction per channel; a
// float result is their mean). Any other name is a depth map.
template <int Points>
void ShadowOrRaytrace(CallContext& c, ArgRef* a, int count) {
  if (Points != 1 || !a[1].s || a[1].s[0] != "raytrace") return ShadowBuiltin<Points>(c, a, count);
  if (!c.state) {
    c.error = "shadow: not available";
    return;
  }
  std::vector<NamedArg> args, options;
  NamedArg p;
  p.type = a[2].type, p.varying = a[2].varying, p.f = a[2].f, p.comps = 3;
  args.push_back(p);
  for (int k = 3; k + 1 < count; k += 2) {
    NamedArg x;
    x.name = a[k].s ? a[k].s[0] : "";
    x.type = a[k + 1].type, x.varying = a[k + 1].varying, x.f = a[k + 1].f, x.s = a[k + 1].s;
    x.comps = Components(a[k + 1].type);
    options.push_back(x);
  }
  const RegData* L = c.state->Global("L");
  NamedArg l;
  l.name = "__L", l.type = BaseType::Vector, l.comps = 3;
  const float zero[3] = {0, 0, 0};
  l.f = L && !L->f.empty() ? L->f.data() : zero;
  l.varying = L && !L->f.empty() && L->varying;
  options.push_back(l);
  std::vector<float> occluded(size_t(c.n) * 3, 0.f);
  Status s = c.host->Service("shadow", c.n, c.mask, args, options, occluded.data());
  if (!s.ok()) {
    c.error = "shadow(\"raytrace\"): " + s.message();
    return;
  }
  const int comps = Components(a[0].type);
  ForPoints(c, a[0], [&](int i) {
    const float* o = &occluded[size_t(i) * 3];
    float* dst = a[0].f + size_t(i) * a[0].stride;
    if (comps == 1) dst[0] = (o[0] + o[1] + o[2]) / 3;
    else for (int k = 0; k < 3; ++k) dst[k] = o[k];
  });
}

// occlusion("map", P, N, samples, ...), the form of shaders written for
// occlusion maps (PRMan 11, Aqsis): an image file is an occlusion map
// (texturing.h); any other file (a point cloud) goes to the host as the
// "filename" option of occlusion(P, N, samples, ...).
void OcclusionWithMap(CallContext& c, ArgRef* a, int count) {
  if (a[1].s && IsImageFile(a[1].s[0])) return OcclusionMapBuiltin(c, a, count);
  std::string option = "filename";
  std::vector<ArgRef> b = {a[0], a[2], a[3], a[4]};
  for (int k = 5; k < count; ++k) b.push_back(a[k]);
  ArgRef name;
  name.type = BaseType::String;
  name.s = &option;
  b.push_back(name);
  b.push_back(a[1]);
  Service(c, b.data(), int(b.size()), "occlusion", 3);
}

Table MakeTable() {
  Table t;
  constexpr unsigned P = kPure;
  // math
#define F1(name, expr) \
  t.Add("f", name, "f", P, PerPoint<[](ArgRef* a, int i) { float x = GetF(a[1], i); SetF(a[0], i, (expr)); }>)
#define F2(name, expr) \
  t.Add("f", name, "ff", P, PerPoint<[](ArgRef* a, int i) { float x = GetF(a[1], i), y = GetF(a[2], i); SetF(a[0], i, (expr)); }>)
#define F3(name, expr)                                                            \
  t.Add("f", name, "fff", P, PerPoint<[](ArgRef* a, int i) {                      \
    float x = GetF(a[1], i), y = GetF(a[2], i), z = GetF(a[3], i); SetF(a[0], i, (expr)); }>)
#define T1(ret, name, par, expr) \
  t.Add(ret, name, par, P, PerPoint<[](ArgRef* a, int i) { Vec3 x = GetT(a[1], i); (void)x; expr; }>)
#define T2(ret, name, par, expr) \
  t.Add(ret, name, par, P, PerPoint<[](ArgRef* a, int i) { Vec3 x = GetT(a[1], i), y = GetT(a[2], i); expr; }>)
  F1("radians", x * float(kPi / 180));
  F1("degrees", x * float(180 / kPi));
  F1("sin", std::sin(x));
  F1("cos", std::cos(x));
  F1("tan", std::tan(x));
  F1("asin", std::asin(Clamp(x, -1, 1)));
  F1("acos", std::acos(Clamp(x, -1, 1)));
  F1("atan", std::atan(x));
  F2("atan", std::atan2(x, y));
  F2("pow", std::pow(x, y));
  F1("exp", std::exp(x));
  F1("sqrt", std::sqrt(std::max(x, 0.f)));
  F1("inversesqrt", 1.f / std::sqrt(x));
  F1("log", std::log(x));
  F2("log", std::log(x) / std::log(y));
  F2("mod", Mod(x, y));
  F1("abs", std::abs(x));
  F1("sign", x > 0 ? 1.f : x < 0 ? -1.f : 0.f);
  F1("floor", std::floor(x));
  F1("ceil", std::ceil(x));
  F1("round", std::round(x));
  F2("min", std::min(x, y));
  F2("max", std::max(x, y));
  F3("clamp", Clamp(x, y, z));
  F3("mix", x * (1 - z) + y * z);
  F2("step", x <= y ? 1.f : 0.f);
  F3("smoothstep", SmoothStep(x, y, z));
  F2("filterstep", x <= y ? 1.f : 0.f);
  T2("T", "min", "TT", SetT(a[0], i, glm::min(x, y)));
  T2("T", "max", "TT", SetT(a[0], i, glm::max(x, y)));
  t.Add("T", "clamp", "TTT", P, PerPoint<[](ArgRef* a, int i) {
    SetT(a[0], i, glm::clamp(GetT(a[1], i), GetT(a[2], i), GetT(a[3], i))); }>);
  t.Add("T", "mix", "TTf", P, PerPoint<[](ArgRef* a, int i) {
    float w = GetF(a[3], i); SetT(a[0], i, GetT(a[1], i) * (1 - w) + GetT(a[2], i) * w); }>);
  t.Add("T", "mix", "TTT", P, PerPoint<[](ArgRef* a, int i) {
    Vec3 w = GetT(a[3], i); SetT(a[0], i, GetT(a[1], i) * (Vec3(1) - w) + GetT(a[2], i) * w); }>);
  t.Add("f", "random", "", kVarying | kNeedsState, Random);
  t.Add("c", "random", "", kVarying | kNeedsState, Random);
  t.Add("p", "random", "", kVarying | kNeedsState, Random);
  // noise family
  F1("noise", Noise1(x));
  F2("noise", Noise4(Vec3(x, y, 0.37f), 0.29f));
  T1("f", "noise", "p", SetF(a[0], i, Noise3(x)));
  T1("f", "noise", "v", SetF(a[0], i, Noise3(x)));
  t.Add("f", "noise", "pf", P, PerPoint<[](ArgRef* a, int i) { SetF(a[0], i, Noise4(GetT(a[1], i), GetF(a[2], i))); }>);
  T1("c", "noise", "p", SetT(a[0], i, Vec3(Noise3(x), Noise3(x + Vec3(31.4f, 17.3f, 9.1f)), Noise3(x - Vec3(11.7f, 23.9f, 5.3f)))));
  T1("p", "noise", "p", SetT(a[0], i, Vec3(Noise3(x), Noise3(x + Vec3(31.4f, 17.3f, 9.1f)), Noise3(x - Vec3(11.7f, 23.9f, 5.3f)))));
  T1("v", "noise", "p", SetT(a[0], i, Vec3(Noise3(x), Noise3(x + Vec3(31.4f, 17.3f, 9.1f)), Noise3(x - Vec3(11.7f, 23.9f, 5.3f)))));
  t.Add("c", "noise", "f", P, PerPoint<[](ArgRef* a, int i) { float x = GetF(a[1], i);
    SetT(a[0], i, Vec3(Noise1(x), Noise1(x + 31.4f), Noise1(x - 11.7f))); }>);
  t.Add("f", "pnoise", "ff", P, PerPoint<[](ArgRef* a, int i) {
    SetF(a[0], i, PeriodicNoise(Vec3(GetF(a[1], i), 0.31f, 0.17f), Vec3(GetF(a[2], i), 0, 0))); }>);
  T2("f", "pnoise", "pp", SetF(a[0], i, PeriodicNoise(x, y)));
  F1("cellnoise", CellNoise3(Vec3(x, 0, 0), 1));
  T1("f", "cellnoise", "p", SetF(a[0], i, CellNoise3(x, 2)));
  T1("c", "cellnoise", "p", SetT(a[0], i, Vec3(CellNoise3(x, 3), CellNoise3(x, 4), CellNoise3(x, 5))));
  T1("p", "cellnoise", "p", SetT(a[0], i, Vec3(CellNoise3(x, 3), CellNoise3(x, 4), CellNoise3(x, 5))));
  // The noise forms added for shaders written for other renderers (1-4
  // arguments, every result type); the older forms above keep their values.
  for (const char* r : {"c", "p", "v"}) {
    t.Add(r, "noise", "ff", P, NoiseOf<NoiseArgs::FF, true, false>);
    t.Add(r, "noise", "pf", P, NoiseOf<NoiseArgs::PF, true, false>);
    t.Add(r, "cellnoise", "f", P, NoiseOf<NoiseArgs::F, true, true>);
    t.Add(r, "cellnoise", "ff", P, NoiseOf<NoiseArgs::FF, true, true>);
    t.Add(r, "cellnoise", "pf", P, NoiseOf<NoiseArgs::PF, true, true>);
  }
  for (const char* r : {"p", "v"}) t.Add(r, "noise", "f", P, NoiseOf<NoiseArgs::F, true, false>);
  t.Add("v", "cellnoise", "p", P, NoiseOf<NoiseArgs::P, true, true>);
  t.Add("f", "cellnoise", "ff", P, NoiseOf<NoiseArgs::FF, false, true>);
  t.Add("f", "cellnoise", "pf", P, NoiseOf<NoiseArgs::PF, false, true>);
  // spline(["basis",] t, values[]); the form with the values as arguments
  // is packed into an array by the compiler.
  t.Add("f", "spline", "sf[f", P, SplineBuiltin);
  t.Add("T", "spline", "sf[T", P, SplineBuiltin);
  t.Add("f", "spline", "f[f", P, SplineCatmullRomBuiltin);
  t.Add("T", "spline", "f[T", P, SplineCatmullRomBuiltin);
  // Component-wise colour math, as other shading compilers accept it.
#define C1(name, expr)                                                           \
  t.Add("c", name, "c", P, PerPoint<[](ArgRef* a, int i) {                       \
    Vec3 v = GetT(a[1], i), r; for (int k = 0; k < 3; ++k) { float x = v[k]; r[k] = (expr); } SetT(a[0], i, r); }>)
#define C2(name, par, expr)                                                      \
  t.Add("c", name, par, P, PerPoint<[](ArgRef* a, int i) {                       \
    Vec3 v = GetT(a[1], i), r; for (int k = 0; k < 3; ++k) {                     \
      float x = v[k], y = a[2].type == BaseType::Float ? GetF(a[2], i) : GetT(a[2], i)[k]; r[k] = (expr); } \
    SetT(a[0], i, r); }>)
  C2("pow", "cf", std::pow(x, y));
  C2("pow", "cc", std::pow(x, y));
  C2("mod", "cf", Mod(x, y));
  C2("mod", "cc", Mod(x, y));
  C2("min", "cf", std::min(x, y));
  C2("max", "cf", std::max(x, y));
  C1("exp", std::exp(x));
  C1("log", std::log(x));
  C1("sqrt", std::sqrt(std::max(x, 0.f)));
  C1("abs", std::abs(x));
  C1("floor", std::floor(x));
  C1("ceil", std::ceil(x));
  C1("round", std::round(x));
  t.Add("c", "clamp", "cff", P, PerPoint<[](ArgRef* a, int i) {
    Vec3 v = GetT(a[1], i); float lo = GetF(a[2], i), hi = GetF(a[3], i);
    SetT(a[0], i, Vec3(Clamp(v.x, lo, hi), Clamp(v.y, lo, hi), Clamp(v.z, lo, hi))); }>);
#undef C1
#undef C2
  // geometric
  T1("f", "xcomp", "T", SetF(a[0], i, x.x));
  T1("f", "ycomp", "T", SetF(a[0], i, x.y));
  T1("f", "zcomp", "T", SetF(a[0], i, x.z));
  t.Add("x", "setxcomp", "&Tf", P, PerPoint<[](ArgRef* a, int i) { a[1].f[size_t(i) * a[1].stride] = GetF(a[2], i); }>);
  t.Add("x", "setycomp", "&Tf", P, PerPoint<[](ArgRef* a, int i) { a[1].f[size_t(i) * a[1].stride + 1] = GetF(a[2], i); }>);
  t.Add("x", "setzcomp", "&Tf", P, PerPoint<[](ArgRef* a, int i) { a[1].f[size_t(i) * a[1].stride + 2] = GetF(a[2], i); }>);
  t.Add("f", "comp", "Tf", P, PerPoint<[](ArgRef* a, int i) {
    int k = std::clamp(FloorToInt(GetF(a[2], i)), 0, 2); SetF(a[0], i, a[1].f[size_t(i) * a[1].stride + k]); }>);
  t.Add("x", "setcomp", "&Tff", P, PerPoint<[](ArgRef* a, int i) {
    int k = std::clamp(FloorToInt(GetF(a[2], i)), 0, 2); a[1].f[size_t(i) * a[1].stride + k] = GetF(a[3], i); }>);
  T1("f", "length", "T", SetF(a[0], i, glm::length(x)));
  t.Add("v", "normalize", "v", P, NormalizeBuiltin);
  t.Add("n", "normalize", "n", P, NormalizeBuiltin);
  T2("f", "distance", "pp", SetF(a[0], i, glm::length(x - y)));
  t.Add("f", "ptlined", "ppp", P, PerPoint<[](ArgRef* a, int i) {
    Vec3 p0 = GetT(a[1], i), p1 = GetT(a[2], i), q = GetT(a[3], i), d = p1 - p0;
    float l2 = glm::dot(d, d), s = (l2 > 0) ? Clamp(glm::dot(q - p0, d) / l2, 0, 1) : 0;
    SetF(a[0], i, glm::length(q - (p0 + s * d))); }>);
  T2("v", "faceforward", "vv", SetT(a[0], i, glm::dot(-y, x) < 0 ? -x : x));
  t.Add("v", "faceforward", "vvv", P, PerPoint<[](ArgRef* a, int i) {
    Vec3 n = GetT(a[1], i); SetT(a[0], i, glm::dot(-GetT(a[2], i), GetT(a[3], i)) < 0 ? -n : n); }>);
  T2("v", "reflect", "vv", SetT(a[0], i, Reflect(x, y)));
  t.Add("v", "refract", "vvf", P, PerPoint<[](ArgRef* a, int i) {
    SetT(a[0], i, Refract(GetT(a[1], i), GetT(a[2], i), GetF(a[3], i))); }>);
  t.Add("x", "fresnel", "vvf&f&f", P, PerPoint<[](ArgRef* a, int i) {
    float kr, kt; Vec3 R, T; Fresnel(GetT(a[1], i), GetT(a[2], i), GetF(a[3], i), kr, kt, R, T);
    SetF(a[4], i, kr); SetF(a[5], i, kt); }>);
  t.Add("x", "fresnel", "vvf&f&f&v&v", P, PerPoint<[](ArgRef* a, int i) {
    float kr, kt; Vec3 R, T; Fresnel(GetT(a[1], i), GetT(a[2], i), GetF(a[3], i), kr, kt, R, T);
    SetF(a[4], i, kr); SetF(a[5], i, kt); SetT(a[6], i, R); SetT(a[7], i, T); }>);
  t.Add("f", "specularbrdf", "vnvf", P, PerPoint<[](ArgRef* a, int i) {
    SetF(a[0], i, SpecularBrdf(GetT(a[1], i), Normalize(GetT(a[2], i)), Normalize(GetT(a[3], i)), GetF(a[4], i))); }>);
  t.Add("c", "specularbrdf", "vnvf", P, PerPoint<[](ArgRef* a, int i) {
    SetT(a[0], i, Vec3(SpecularBrdf(GetT(a[1], i), Normalize(GetT(a[2], i)), Normalize(GetT(a[3], i)), GetF(a[4], i)))); }>);
  // spaces
  constexpr unsigned S = kNeedsState;
  t.Add("p", "transform", "sp", S, XTo<XKind::Point>);
  t.Add("p", "transform", "ssp", S, XFromTo<XKind::Point>);
  t.Add("p", "transform", "mp", P, XMatrix<XKind::Point>);
  t.Add("p", "transform", "smp", S, XFromMatrix<XKind::Point>);
  t.Add("v", "vtransform", "sv", S, XTo<XKind::Vector>);
  t.Add("v", "vtransform", "ssv", S, XFromTo<XKind::Vector>);
  t.Add("v", "vtransform", "mv", P, XMatrix<XKind::Vector>);
  t.Add("v", "vtransform", "smv", S, XFromMatrix<XKind::Vector>);
  t.Add("n", "ntransform", "sn", S, XTo<XKind::Normal>);
  t.Add("n", "ntransform", "ssn", S, XFromTo<XKind::Normal>);
  t.Add("n", "ntransform", "mn", P, XMatrix<XKind::Normal>);
  t.Add("n", "ntransform", "smn", S, XFromMatrix<XKind::Normal>);
  t.Add("c", "ctransform", "sc", P, CTransformTo);
  t.Add("c", "ctransform", "ssc", P, CTransformFromTo);
  t.Add("m", "spacematrix", "s", S, SpaceMatrixFn);  // internal: `matrix "space" ...`
  t.Add("m", "matrixfromto", "ss", S, MatrixFromTo);
  t.Add("f", "depth", "p", S, PerPoint<[](ArgRef* a, int i) { SetF(a[0], i, GetT(a[1], i).z); }>);
  // derivatives over the grid
  t.Add("f", "Du", "f", kVarying | S, DerivFn<true>);
  t.Add("f", "Dv", "f", kVarying | S, DerivFn<false>);
  t.Add("T", "Du", "T", kVarying | S, DerivFn<true>);
  t.Add("T", "Dv", "T", kVarying | S, DerivFn<false>);
  t.Add("f", "Deriv", "ff", kVarying | S, DerivGeneral);
  t.Add("T", "Deriv", "Tf", kVarying | S, DerivGeneral);
  t.Add("n", "calculatenormal", "p", kVarying | S, CalculateNormal);
  t.Add("f", "area", "p", kVarying | S, Area);
  // colour and matrix components
  t.Add("f", "comp", "mff", P, PerPoint<[](ArgRef* a, int i) {
    int r = std::clamp(FloorToInt(GetF(a[2], i)), 0, 3), c = std::clamp(FloorToInt(GetF(a[3], i)), 0, 3);
    SetF(a[0], i, a[1].f[size_t(i) * a[1].stride + r * 4 + c]); }>);
  t.Add("x", "setcomp", "&mfff", P, PerPoint<[](ArgRef* a, int i) {
    int r = std::clamp(FloorToInt(GetF(a[2], i)), 0, 3), c = std::clamp(FloorToInt(GetF(a[3], i)), 0, 3);
    a[1].f[size_t(i) * a[1].stride + r * 4 + c] = GetF(a[4], i); }>);
  t.Add("f", "determinant", "m", P, PerPoint<[](ArgRef* a, int i) {
    Matrix16 m = GetM(a[1], i); glm::mat4 g;
    for (int r = 0; r < 4; ++r) for (int c = 0; c < 4; ++c) g[r][c] = m.m[r * 4 + c];
    SetF(a[0], i, glm::determinant(g)); }>);
  t.Add("m", "translate", "mv", P, PerPoint<[](ArgRef* a, int i) {
    Matrix16 tr; Vec3 v = GetT(a[2], i); tr.m[12] = v.x, tr.m[13] = v.y, tr.m[14] = v.z;
    SetM(a[0], i, MatMul(tr, GetM(a[1], i))); }>);
  t.Add("m", "scale", "mp", P, PerPoint<[](ArgRef* a, int i) {
    Matrix16 s; Vec3 v = GetT(a[2], i); s.m[0] = v.x, s.m[5] = v.y, s.m[10] = v.z;
    SetM(a[0], i, MatMul(s, GetM(a[1], i))); }>);
  t.Add("m", "rotate", "mfv", P, PerPoint<[](ArgRef* a, int i) {
    // Rotation by angle (radians) about axis, right-handed, row-vector form.
    Vec3 ax = Normalize(GetT(a[3], i)); float th = GetF(a[2], i), c = std::cos(th), s = std::sin(th), C = 1 - c;
    Matrix16 r; float x = ax.x, y = ax.y, z = ax.z;
    float R[9] = {x * x * C + c, x * y * C + z * s, x * z * C - y * s,
                  x * y * C - z * s, y * y * C + c, y * z * C + x * s,
                  x * z * C + y * s, y * z * C - x * s, z * z * C + c};
    for (int r0 = 0; r0 < 3; ++r0) for (int c0 = 0; c0 < 3; ++c0) r.m[r0 * 4 + c0] = R[r0 * 3 + c0];
    SetM(a[0], i, MatMul(r, GetM(a[1], i))); }>);
  // strings
  t.Add("s", "format", "s", kPure | kVariadic, Format);
  t.Add("x", "printf", "s", kVariadic, Printf);
  t.Add("s", "concat", "ss", kPure | kVariadic, Concat);
  t.Add("f", "match", "ss", kPure, Match);
  t.Add("f", "arraylength", "[f", kPure, ArrayLength);
  t.Add("f", "arraylength", "[T", kPure, ArrayLength);
  t.Add("f", "arraylength", "[s", kPure, ArrayLength);
  t.Add("f", "arraylength", "[m", kPure, ArrayLength);
  // lighting
  t.Add("c", "ambient", "", kVarying | S, Ambient);
  t.Add("c", "diffuse", "n", kVarying | S, Diffuse);
  t.Add("c", "specular", "nvf", kVarying | S, Specular);
  t.Add("c", "phong", "nvf", kVarying | S, Phong);
  // message passing and renderer queries (message.cpp): (name, output variable)
  for (const char* out : {"s&f", "s&s", "s&T", "s&m"}) {
    t.Add("f", "lightsource", out, kVarying | S, LightsourceFn);
    t.Add("f", "surface", out, kVarying | S, SurfaceMessageFn);
    t.Add("f", "displacement", out, kVarying | S, DisplacementMessageFn);
    t.Add("f", "atmosphere", out, kVarying | S, AtmosphereMessageFn);
    t.Add("f", "attribute", out, S, AttributeFn);
    t.Add("f", "option", out, S, OptionFn);
    t.Add("f", "rendererinfo", out, S, RendererInfoFn);
  }
  // ... into arrays: option("Format", uniform float fmt[3]).
  for (const char* out : {"s&[f", "s&[T"}) {
    t.Add("f", "attribute", out, S, AttributeArrayFn);
    t.Add("f", "option", out, S, OptionArrayFn);
    t.Add("f", "rendererinfo", out, S, RendererInfoArrayFn);
  }
  // renderer services (variadic options)
  constexpr unsigned V = kVarying | kVariadic | S;
  t.Add("f", "occlusion", "pnf", V, Service_occlusion);
  t.Add("f", "occlusion", "spnf", V, OcclusionWithMap);
  t.Add("c", "indirectdiffuse", "pnf", V, Service_indirectdiffuse);
  t.Add("c", "trace", "pv", V, Service_trace);
  t.Add("c", "transmission", "pp", V, Service_transmission);
  // Point clouds, brick maps and image lookups (bake3d.cpp, texturing.cpp).
  t.Add("f", "bake3d", "ssTn", V, Bake3dBuiltin);
  t.Add("f", "texture3d", "sTn", V, Texture3dBuiltin);
  for (const char* r : {"f", "c"}) {
    t.Add(r, "texture", "s", V, TextureBuiltin<0>);
    t.Add(r, "texture", "sff", V, TextureBuiltin<2>);
    t.Add(r, "texture", "sffffffff", V, TextureBuiltin<8>);
    t.Add(r, "environment", "sv", V, EnvironmentBuiltin<1>);
    t.Add(r, "environment", "svvvv", V, EnvironmentBuiltin<4>);
    t.Add(r, "shadow", "sp", V, ShadowOrRaytrace<1>);
    t.Add(r, "shadow", "spppp", V, ShadowBuiltin<4>);
  }
  t.Add("s", "texturechannel", "sf", kPure, TextureChannelBuiltin);  // "name"[k]
#undef F1
#undef F2
#undef F3
#undef T1
#undef T2
  return t;
}

}  // namespace

const std::vector<Builtin>& Builtins() {
  static const std::vector<Builtin> list = MakeTable().list;
  return list;
}

const Builtin* FindBuiltin(const std::string& key) {
  static const std::map<std::string, const Builtin*> index = [] {
    std::map<std::string, const Builtin*> m;
    for (const Builtin& b : Builtins()) m.emplace(b.key, &b);
    return m;
  }();
  auto it = index.find(key);
  return it == index.end() ? nullptr : it->second;
}

}  // namespace shl::sl
