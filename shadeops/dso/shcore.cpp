#include "shadeops/dso/shcore.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>

#include "pointcloud.h"
#include "shadeops/sh/basis.h"
#include "shadeops/sh/irradiance.h"
#include "shadeops/sh/rotation.h"
#include "util/math.h"

namespace shl::dso {
namespace {

bool UnitDirection(const float d[3], Vec3* out) {
  const Vec3 v(d[0], d[1], d[2]);
  const float len = glm::length(v);
  if (!(len > 0.0f) || !std::isfinite(len)) return false;
  *out = v / len;
  return true;
}

// Y_i(dir) for `bands` bands into y (room for kShMaxBands^2 floats).
void Eval(int bands, const Vec3& dir, float* y) {
  if (bands <= kShMaxFastBands)
    ShEvalFast(bands, dir, y);
  else
    ShEvalGeneric(bands, dir, y);
}

// Y_i(dir) for the complete bands of an array of `length`; returns the band
// count, 0 (y untouched) for an empty array or a zero direction.
int EvalForLength(int length, const float dir[3], float* y) {
  const int bands = BandsForLength(length);
  Vec3 d;
  if (bands == 0 || !UnitDirection(dir, &d)) return 0;
  Eval(bands, d, y);
  return bands;
}

bool ValidLm(float lf, float mf, int* l, int* m) {
  if (!std::isfinite(lf) || !std::isfinite(mf)) return false;
  *l = int(std::lround(lf));
  *m = int(std::lround(mf));
  return *l >= 0 && *l < kShMaxBands && *m >= -*l && *m <= *l;
}

}  // namespace

int BandsForLength(int length) {
  if (length <= 0) return 0;
  int b = int(std::sqrt(double(length)));
  while (b * b > length) --b;
  while ((b + 1) * (b + 1) <= length) ++b;
  return b < kShMaxBands ? b : kShMaxBands;
}

float BasisLm(float lf, float mf, float theta, float phi) {
  int l, m;
  if (!ValidLm(lf, mf, &l, &m) || !std::isfinite(theta) || !std::isfinite(phi)) return 0.0f;
  return float(ShBasis(l, m, theta, phi));
}

float BasisLmDir(float lf, float mf, const float dir[3]) {
  int l, m;
  Vec3 d;
  if (!ValidLm(lf, mf, &l, &m) || !UnitDirection(dir, &d)) return 0.0f;
  float y[kShMaxBands * kShMaxBands];
  Eval(l + 1, d, y);
  return y[ShIndex(l, m)];
}

float Reconstruct(const float* c, int length, const float dir[3]) {
  float y[kShMaxBands * kShMaxBands];
  const int bands = EvalForLength(length, dir, y);
  float sum = 0;
  for (int i = 0; i < bands * bands; ++i) sum += c[i] * y[i];
  return sum;
}

void EvalBasis(const float dir[3], float* out, int length) {
  const int bands = EvalForLength(length, dir, out);
  for (int i = bands * bands; i < length; ++i) out[i] = 0.0f;
}

void Project(float* c, int length, const float dir[3], float value, float weight) {
  float y[kShMaxBands * kShMaxBands];
  const int bands = EvalForLength(length, dir, y);
  const float w = value * weight;
  for (int i = 0; i < bands * bands; ++i) c[i] += w * y[i];
}

float Irradiance(const float* lighting, int length, const float n[3]) {
  float y[kShMaxBands * kShMaxBands];
  const int bands = EvalForLength(length, n, y);
  double sum = 0;
  for (int l = 0; l < bands; ++l) {
    const double a = ShIrradianceFactor(l);
    if (a == 0.0) continue;
    for (int m = -l; m <= l; ++m) sum += a * lighting[ShIndex(l, m)] * y[ShIndex(l, m)];
  }
  return float(sum);
}

bool RotateInPlace(float* c, int length, const float m[16]) {
  const int bands = BandsForLength(length);
  if (bands == 0) return true;
  // Row-vector RSL matrix: v' = v * M, so the column-vector rotation is the
  // transpose of the upper 3x3; glm is column-major, r[col][row].
  DMat3 r;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) r[col][row] = m[4 * col + row];
  for (int col = 0; col < 3; ++col) {
    const double len = glm::length(r[col]);
    if (!(len > 0.0) || !std::isfinite(len)) return false;
    r[col] /= len;
  }
  // A reflection (RenderMan's left-handed camera seen from a right-handed
  // world, as meshtoptc and RenderMan for Maya write world2eye) is accepted:
  // MakeOrthogonal folds in the parity Y_lm(-w) = (-1)^l Y_lm(w).
  Expected<ShRotation> rot = ShRotation::MakeOrthogonal(bands, r);
  if (!rot) return false;
  rot->Apply(c, c);
  return true;
}

bool World2Eye(const char* filename, float out[16], std::string* error) {
  struct Entry {
    std::filesystem::file_time_type mtime;
    bool ok = false;
    float m[16];
  };
  static std::mutex mutex;
  static std::map<std::string, Entry> cache;
  error->clear();
  for (int i = 0; i < 16; ++i) out[i] = i % 5 == 0 ? 1.0f : 0.0f;
  const std::string name = filename ? filename : "";
  std::error_code ec;
  auto mtime = std::filesystem::last_write_time(name, ec);
  if (ec) mtime = {};  // missing file: cached (and reported) once until it appears
  std::lock_guard lock(mutex);
  auto it = cache.find(name);
  if (it != cache.end() && it->second.mtime == mtime) {
    if (it->second.ok) std::copy(it->second.m, it->second.m + 16, out);
    return it->second.ok;
  }
  Entry e;
  e.mtime = mtime;
  PtcPointCloud cloud = name.empty() ? nullptr : PtcSafeOpenPointCloudFile(name.c_str());
  if (cloud) {
    e.ok = PtcGetPointCloudInfo(cloud, "world2eye", e.m) == 1;
    PtcClosePointCloudFile(cloud);
  }
  if (e.ok)
    std::copy(e.m, e.m + 16, out);
  else
    *error = name.empty() ? std::string("getWorld2Eye: empty point cloud file name; using the identity")
                          : "getWorld2Eye: cannot read world2eye of point cloud \"" + name +
                                "\"; using the identity";
  cache[name] = e;
  return e.ok;
}

}  // namespace shl::dso
