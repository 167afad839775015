// rx.h's renderer services for plugins, answered for the plugin call in
// progress on this thread (RxCallScope). Exported from executables through
// rx.list so dlopened plugins resolve them.
#include <cstring>
#include <string>
#include <vector>

#include "renderer/sl/builtins.h"
#include "renderer/sl/rxhost.h"
#include "shadeops/api/rx.h"

namespace shl::sl {
namespace {
thread_local Shader::State* tState = nullptr;
thread_local std::vector<std::string> tStrings;  // RxInfoStringV results

// The shading language's noise() offsets for the second and third outputs.
const Vec3 kOffset1(31.4f, 17.3f, 9.1f), kOffset2(-11.7f, -23.9f, -5.3f);

float NoiseN(int dim, const float* in, const Vec3& offset) {
  switch (dim) {
    case 1: return Noise1(in[0] + offset.x);
    case 2: return Noise4(Vec3(in[0], in[1], 0.37f) + offset, 0.29f);
    case 3: return Noise3(Vec3(in[0], in[1], in[2]) + offset);
    default: return Noise4(Vec3(in[0], in[1], in[2]) + offset, in[3]);
  }
}

RtInt Query(const char* function, const char* name, RtPointer result, RtInt resultlen,
            RxInfoType_t* type, RtInt* count) {
  if (!tState || !name || !result) return 1;
  std::vector<float> f;
  std::vector<std::string> s;
  if (!tState->host->Query(function, name, f, s)) return 1;
  if (!s.empty()) {
    if (size_t(resultlen) < s.size() * sizeof(char*)) return 1;
    tStrings = std::move(s);
    for (size_t k = 0; k < tStrings.size(); ++k) static_cast<const char**>(result)[k] = tStrings[k].c_str();
    if (type) *type = RxInfoStringV;
    if (count) *count = RtInt(tStrings.size());
    return 0;
  }
  if (size_t(resultlen) < f.size() * sizeof(float)) return 1;
  std::memcpy(result, f.data(), f.size() * sizeof(float));
  if (type) *type = RxInfoFloat;
  if (count) *count = RtInt(f.size());
  return 0;
}

bool FromTo(const char* from, const char* to, Matrix16& m) {
  Matrix16 toCurrent, fromCurrent;
  if (!tState || !from || !to || !tState->SpaceMatrix(from, toCurrent) || !tState->SpaceMatrix(to, fromCurrent))
    return false;
  if (!MatInverse(fromCurrent, fromCurrent)) return false;
  m = MatMul(toCurrent, fromCurrent);
  return true;
}
}  // namespace

RxCallScope::RxCallScope(Shader::State& s) : previous_(tState) { tState = &s; }
RxCallScope::~RxCallScope() { tState = previous_; }

}  // namespace shl::sl

using shl::sl::Matrix16;

extern "C" {

RtInt RxNoise(RtInt inDimension, RtFloat* in, RtInt outDimension, RtFloat* out) {
  if (inDimension < 1 || inDimension > 4 || (outDimension != 1 && outDimension != 3) || !in || !out) return 1;
  out[0] = shl::sl::NoiseN(inDimension, in, shl::Vec3(0));
  if (outDimension == 3) {
    out[1] = shl::sl::NoiseN(inDimension, in, shl::sl::kOffset1);
    out[2] = shl::sl::NoiseN(inDimension, in, shl::sl::kOffset2);
  }
  return 0;
}

RtInt RxPNoise(RtInt, RtFloat*, RtFloat*, RtInt, RtFloat*) { return 1; }  // not provided (docs/plugins.md)

RtInt RxCellNoise(RtInt inDimension, RtFloat* in, RtInt outDimension, RtFloat* out) {
  if (inDimension < 1 || inDimension > 4 || outDimension < 1 || outDimension > 3 || !in || !out) return 1;
  int c[4] = {0, 0, 0, 0};
  for (int k = 0; k < inDimension; ++k) c[k] = shl::sl::FloorToInt(in[k]);
  for (int k = 0; k < outDimension; ++k)
    out[k] = float(shl::sl::HashInts(c[0], c[1], c[2], c[3] * 7 + k) >> 8) / float(1 << 24);
  return 0;
}

RtInt RxAttribute(const char* name, RtPointer result, RtInt resultlen, RxInfoType_t* type, RtInt* count) {
  return shl::sl::Query("attribute", name, result, resultlen, type, count);
}
RtInt RxOption(const char* name, RtPointer result, RtInt resultlen, RxInfoType_t* type, RtInt* count) {
  return shl::sl::Query("option", name, result, resultlen, type, count);
}
RtInt RxRendererInfo(const char* name, RtPointer result, RtInt resultlen, RxInfoType_t* type, RtInt* count) {
  return shl::sl::Query("rendererinfo", name, result, resultlen, type, count);
}
RtInt RxTextureInfo(const char*, const char*, RtPointer, RtInt, RxInfoType_t*, RtInt*) {
  return 1;  // the texture system answers textureinfo() (not through this interface yet)
}

RtInt RxTransform(RtToken fromspace, RtToken tospace, RtFloat, RtMatrix result) {
  Matrix16 m;
  if (!result || !shl::sl::FromTo(fromspace, tospace, m)) return 1;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) result[r][c] = m.m[r * 4 + c];
  return 0;
}

RtInt RxTransformPoints(RtToken fromspace, RtToken tospace, RtInt n, RtPoint p[], RtFloat) {
  Matrix16 m;
  if (n < 0 || (n > 0 && !p) || !shl::sl::FromTo(fromspace, tospace, m)) return 1;
  for (RtInt i = 0; i < n; ++i) {
    shl::Vec3 q = shl::sl::TransformPoint(m, shl::Vec3(p[i][0], p[i][1], p[i][2]));
    p[i][0] = q.x, p[i][1] = q.y, p[i][2] = q.z;
  }
  return 0;
}

}  // extern "C"
