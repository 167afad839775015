// What the tracing shadeops (occlusion, gather, trace, transmission,
// ray-traced shadow, indirectdiffuse) share: the stratified ray directions
// of a shading point and the reading of their options.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "raytrace/scene.h"
#include "renderer/reyes/grid.h"
#include "renderer/reyes/shading.h"
#include "renderer/sl/vm.h"
#include "shadeops/sh/sampling.h"
#include "util/error.h"
#include "util/random.h"

namespace shl::reyes {

// cos and sin of 2 pi Phi_2(k) (the radical inverse of the Hammersley
// set's second coordinate), from a table for the first 4096 samples: shared by
// every point, so a ray costs no sine or cosine of its own.
struct UnitAngle {
  float c, s;
};
constexpr int kHammersleyAngleTable = 4096;
inline std::vector<UnitAngle> MakeHammersleyAngles() {
  std::vector<UnitAngle> t(kHammersleyAngleTable);
  for (int j = 0; j < kHammersleyAngleTable; ++j) {
    const double a = 2 * std::numbers::pi * RadicalInverse(uint64_t(j), 2);
    t[size_t(j)] = {float(std::cos(a)), float(std::sin(a))};
  }
  return t;
}
// Made when the program starts (a namespace-scope variable, so a lookup per
// ray checks no function-local guard).
inline const std::vector<UnitAngle> gHammersleyAngles = MakeHammersleyAngles();
inline UnitAngle HammersleyAngle(int k) {
  if (k >= 0 && k < kHammersleyAngleTable) return gHammersleyAngles[size_t(k)];
  const double a = 2 * std::numbers::pi * RadicalInverse(uint64_t(k), 2);
  return {float(std::cos(a)), float(std::sin(a))};
}

// The directions of one point: samples in the cone of half-angle `angle`
// around the unit axis, sample k of n a Hammersley point
// ((k + 1/2)/n, Phi_2(k)) shifted by the point's own random offset
// (Cranley-Patterson rotation, so neighbouring points do not share
// directions), mapped uniformly in solid angle or cosine-weighted. The shift
// of the second coordinate is an angle about the axis: the sample's angle
// (HammersleyAngle) turned by the point's.
class ConeSampler {
 public:
  // The cone's extent, computed once per call when the angle is uniform.
  struct Cone {
    explicit Cone(float angle)
        : sinMax(std::sin(std::clamp(angle, 0.0f, float(std::numbers::pi / 2)))),
          oneMinusCosMax(1 - std::cos(std::clamp(angle, 0.0f, float(std::numbers::pi)))), angle(angle) {}
    float sinMax, oneMinusCosMax, angle;
  };
  ConeSampler(const Vec3& axis, const Cone& cone, bool cosine, uint64_t pointSeed)
      : n_(axis), cosine_(cosine), sinMax_(cone.sinMax), oneMinusCosMax_(cone.oneMinusCosMax) {
    OrthonormalTangents(axis, t_, b_);
    SplitMix64 rng{pointSeed};
    shift1_ = rng.UniformFloat();
    const float turn = 2 * float(std::numbers::pi) * rng.UniformFloat();
    turnC_ = std::cos(turn), turnS_ = std::sin(turn);
  }
  // Inlined into the ray loops: it runs once per ray.
  [[gnu::always_inline]] Vec3 operator()(int k, int n) const {
    float u1 = (float(k) + 0.5f) / float(n) + shift1_;
    u1 -= std::floor(u1);
    float cosT, sinT;
    if (cosine_) {
      sinT = std::sqrt(u1) * sinMax_;
      cosT = std::sqrt(std::max(0.0f, 1 - sinT * sinT));
    } else {
      cosT = 1 - u1 * oneMinusCosMax_;
      sinT = std::sqrt(std::max(0.0f, 1 - cosT * cosT));
    }
    const UnitAngle a = HammersleyAngle(k);
    const float c = a.c * turnC_ - a.s * turnS_, s = a.s * turnC_ + a.c * turnS_;
    return sinT * c * t_ + sinT * s * b_ + cosT * n_;
  }

  // Samples k0 .. k0 + count - 1 of n (each k < n) into dx, dy, dz: the
  // values operator() gives, bit for bit, computed in blocks of fixed length
  // that the compiler turns into SIMD code (raysampling.cpp, built with -O3:
  // a gather batch makes hundreds of rays per point).
  void Directions(int k0, int count, int n, float* dx, float* dy, float* dz) const;

 private:
  template <bool kCosine>
  void Block(const float* u, const float* ca, const float* sa, int n, float* ox, float* oy, float* oz) const;

  Vec3 n_, t_, b_;
  bool cosine_;
  float shift1_ = 0, turnC_ = 1, turnS_ = 0, sinMax_ = 1, oneMinusCosMax_ = 1;
};

// --- mblur: the times of a point's rays over the shutter, as fractions in
// [0, 1) (what a RayScene's moving meshes take): ray k at the radical
// inverse of k in base 3 shifted by the point's own offset, so that with
// its direction's (k + 1/2)/n and Phi_2(k) (ConeSampler) a point's rays
// form a three-dimensional Hammersley set and time does not follow
// direction. All 0 (shutter open, where Reyes shades) when nothing in the
// scene moves.
// Whether the rays of a grid's points take times over the shutter: when
// something in the ray scene moves, unless the grid itself moves. A moving
// grid is shaded at shutter open, so its rays start where it was then; at a
// later time its own moved surface would lie across them and it would
// shadow itself (moving the origins with the point is not done yet).
inline bool RaysOverShutter(bool sceneMoves, const Grid* grid) {
  return sceneMoves && !(grid && !grid->motionP.empty());
}

// Radical inverses in base 3 of the first ray indices, made once at load
// time (as gHammersleyAngles) so that no ray pays a function-local static's
// guard.
constexpr int kRayTimeTable = 4096;
inline std::vector<float> MakeRayTimes() {
  std::vector<float> t(kRayTimeTable);
  for (int j = 0; j < kRayTimeTable; ++j) t[size_t(j)] = float(RadicalInverse(uint64_t(j), 3));
  return t;
}
inline const std::vector<float> gRayTimes = MakeRayTimes();

class RayTimes {
 public:
  RayTimes(bool moving, uint64_t pointSeed)
      : moving_(moving), shift_(moving ? SplitMix64{pointSeed ^ 0x71e5ull}.UniformFloat() : 0.f) {}
  bool Moving() const { return moving_; }
  float operator()(int k) const {
    if (!moving_) return 0;
    const float t =
        (k >= 0 && k < kRayTimeTable ? gRayTimes[size_t(k)] : float(RadicalInverse(uint64_t(k), 3))) + shift_;
    return t - std::floor(t);
  }

 private:
  bool moving_;
  float shift_;
};

// Ray r at time t (RayTimes).
inline Ray AtTime(Ray r, float t) {
  r.time = t;
  return r;
}

inline const sl::NamedArg* FindOption(const std::vector<sl::NamedArg>& options, const char* name) {
  for (const sl::NamedArg& o : options)
    if (o.name == name) return &o;
  return nullptr;
}

// A float option looked up once per call, read per point.
class FloatOption {
 public:
  FloatOption(const std::vector<sl::NamedArg>& options, const char* name) {
    const sl::NamedArg* o = FindOption(options, name);
    if (o && o->f && o->type != sl::BaseType::String) values_ = o->f, stride_ = o->varying ? size_t(o->comps) : 0;
  }
  bool Given() const { return values_ != nullptr; }
  float At(int i, float fallback) const { return values_ ? values_[size_t(i) * stride_] : fallback; }

 private:
  const float* values_ = nullptr;
  size_t stride_ = 0;
};

inline std::string StringOption(const std::vector<sl::NamedArg>& options, const char* name, const std::string& fallback) {
  const sl::NamedArg* o = FindOption(options, name);
  return o && o->s ? o->s[0] : fallback;
}

inline Vec3 ReadVec(const float* base, int stride, int i) {
  const float* p = base + size_t(i) * size_t(stride);
  return {p[0], p[1], p[2]};
}

inline Vec3 UnitOr(const Vec3& v, const Vec3& fallback) {
  const float l = glm::length(v);
  return std::isfinite(l) && l > 0 ? v / l : fallback;
}

// The per-point seed of ray directions: the grid's random seed and the index.
inline uint64_t PointSeed(const Grid* g, int i, uint64_t salt) {
  return SplitMix64{(g ? g->randomSeed : 0) ^ (uint64_t(uint32_t(i)) << 20) ^ salt}.Next();
}

constexpr int kRaysPerStream = 4096;

// A sample count as the shader gave it: NaN and negative counts are 0, huge
// ones are capped at 2^20 (then traced in several streams).
inline int SampleCount(float samples) {
  return std::isfinite(samples) ? int(std::clamp(samples, 0.0f, float(1 << 20))) : 0;
}

// True when d can be an axis or direction: finite and not zero.
inline bool ValidAxis(const Vec3& d) {
  const float l = glm::length(d);
  return std::isfinite(l) && l > 0;
}

// gather's "samplebase": the ray origin moved within the point's
// micropolygon, base times a random offset in (-1/2, 1/2) along du*dPdu and
// dv*dPdv (0 without a grid topology).
inline Vec3 SampleBaseOffset(const Grid* g, int i, float base, uint64_t pointSeed, int sample) {
  if (!g || g->nu < 2 || size_t(i) * 3 + 2 >= g->dPdu.size() || !std::isfinite(base)) return Vec3(0);
  SplitMix64 rng{pointSeed ^ (uint64_t(uint32_t(sample)) << 40) ^ 0x5ba5e};
  const float a = rng.UniformFloat() - 0.5f, b = rng.UniformFloat() - 0.5f;
  const float* pu = &g->dPdu[size_t(i) * 3];
  const float* pv = &g->dPdv[size_t(i) * 3];
  return base * (a * g->du * Vec3(pu[0], pu[1], pu[2]) + b * g->dv * Vec3(pv[0], pv[1], pv[2]));
}

// Reports message as a warning the first time it is seen in the frame.
inline void WarnOnce(OnceWarnings* warnings, const std::string& message) {
  if (warnings && warnings->First(message)) Report(Severity::Warning, {}, message);
}

}  // namespace shl::reyes
