// Built-in functions of the shading language: signatures for the compiler's
// overload resolution and grid implementations for the VM (also used by the
// compiler to fold calls whose arguments are all constants).
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "renderer/sl/ast.h"
#include "renderer/sl/vm.h"
#include "util/math.h"

namespace shl::sl {

// One operand of a built-in call as the implementation sees it.
struct ArgRef {
  float* f = nullptr;       // first value
  int stride = 0;           // floats between points (0 = uniform)
  std::string* s = nullptr; // strings (uniform only)
  BaseType type = BaseType::Float;
  bool varying = false;
  int len = -1;             // array length, -1 if not an array
  size_t elemStride = 0;    // floats between array elements
};

struct CallContext {
  int n = 1;                       // grid points
  const uint8_t* mask = nullptr;   // active points (null = all)
  int uSize = 0, vSize = 0;        // grid topology for derivatives
  Shader::State* state = nullptr;  // null when folding constants
  ShadingHost* host = nullptr;
  std::string error;               // set by an implementation to fail the call
  bool Active(int i) const { return !mask || mask[i]; }
};

using BuiltinFn = void (*)(CallContext& c, ArgRef* args, int count);

enum BuiltinFlags : unsigned {
  kPure = 1,           // may be folded at compile time
  kVarying = 2,        // result varying even with uniform arguments
  kVariadic = 4,       // takes extra ("name", value) pairs after the fixed args
  kNeedsState = 8,     // needs the running shader (spaces, host, grid)
};

struct Builtin {
  std::string name;
  BaseType ret;
  std::vector<BaseType> params;
  std::vector<bool> outputs;  // parameter is written (an lvalue)
  std::vector<bool> arrays;   // parameter is an array
  unsigned flags;
  BuiltinFn fn;
  std::string key;  // "name(params)ret", stable across versions: stored in .slx
};

const std::vector<Builtin>& Builtins();
const Builtin* FindBuiltin(const std::string& key);

// floor(x) as an int without undefined behaviour: NaN gives 0, values past
// +-2^30 saturate (shader values may be anything, including inf).
inline int FloorToInt(float x) {
  if (!(x == x)) return 0;
  float f = std::floor(x);
  return f >= 1073741824.f ? (1 << 30) : f <= -1073741824.f ? -(1 << 30) : int(f);
}

// Per-point helpers for implementations.
inline float GetF(const ArgRef& a, int i) { return a.f[size_t(i) * a.stride]; }
inline Vec3 GetT(const ArgRef& a, int i) {
  const float* p = a.f + size_t(i) * a.stride;
  return {p[0], p[1], p[2]};
}
inline void SetF(const ArgRef& a, int i, float v) { a.f[size_t(i) * a.stride] = v; }
inline void SetT(const ArgRef& a, int i, const Vec3& v) {
  float* p = a.f + size_t(i) * a.stride;
  p[0] = v.x, p[1] = v.y, p[2] = v.z;
}
inline Matrix16 GetM(const ArgRef& a, int i) {
  Matrix16 m;
  for (int k = 0; k < 16; ++k) m.m[k] = a.f[size_t(i) * a.stride + k];
  return m;
}
inline void SetM(const ArgRef& a, int i, const Matrix16& m) {
  for (int k = 0; k < 16; ++k) a.f[size_t(i) * a.stride + k] = m.m[k];
}

// Runs body(i) for the points a result needs: just 0 for a uniform result.
template <typename F>
inline void ForPoints(const CallContext& c, const ArgRef& result, F&& body) {
  if (!result.varying) {
    body(0);
    return;
  }
  if (!c.mask) {
    for (int i = 0; i < c.n; ++i) body(i);
  } else {
    for (int i = 0; i < c.n; ++i)
      if (c.mask[i]) body(i);
  }
}

// Matrix helpers (row-vector convention).
Matrix16 MatMul(const Matrix16& a, const Matrix16& b);
bool MatInverse(const Matrix16& a, Matrix16& inv);
Vec3 TransformPoint(const Matrix16& m, const Vec3& p);
Vec3 TransformVector(const Matrix16& m, const Vec3& v);
Vec3 TransformNormal(const Matrix16& inverse, const Vec3& n);  // uses the inverse's transpose
// Colour-space conversions used by ctransform and `color "space" (...)`.
bool ColorToRgb(const std::string& space, const Vec3& c, Vec3& rgb);
bool ColorFromRgb(const std::string& space, const Vec3& rgb, Vec3& c);
// Integer lattice hash shared by the noise functions and random().
uint32_t HashInts(int32_t x, int32_t y, int32_t z, int32_t w);
// spline(basis, t, values[]) and spline(t, values[]) (catmull-rom), for
// float and triple values (builtins_spline.cpp).
void SplineBuiltin(CallContext& c, ArgRef* a, int count);
void SplineCatmullRomBuiltin(CallContext& c, ArgRef* a, int count);
// Perlin-style gradient noise in [0,1] and its periodic form.
float Noise1(float x);
float Noise3(const Vec3& p);
float Noise4(const Vec3& p, float t);

}  // namespace shl::sl
