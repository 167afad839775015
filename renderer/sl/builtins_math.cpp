// Matrix, colour-space and noise helpers used by the built-in functions.
#include <algorithm>
#include <cstdint>

#include "renderer/sl/builtins.h"

namespace shl::sl {

Matrix16 MatMul(const Matrix16& a, const Matrix16& b) {
  Matrix16 r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a.m[i * 4 + k] * b.m[k * 4 + j];
      r.m[i * 4 + j] = s;
    }
  return r;
}

bool MatInverse(const Matrix16& a, Matrix16& inv) {
  // Gauss-Jordan elimination with partial pivoting, in double.
  double m[4][8];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      m[i][j] = a.m[i * 4 + j];
      m[i][j + 4] = i == j;
    }
  for (int c = 0; c < 4; ++c) {
    int p = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::abs(m[r][c]) > std::abs(m[p][c])) p = r;
    if (std::abs(m[p][c]) < 1e-30) return false;
    if (p != c)
      for (int j = 0; j < 8; ++j) std::swap(m[p][j], m[c][j]);
    double d = 1.0 / m[c][c];
    for (int j = 0; j < 8; ++j) m[c][j] *= d;
    for (int r = 0; r < 4; ++r) {
      if (r == c) continue;
      double f = m[r][c];
      for (int j = 0; j < 8; ++j) m[r][j] -= f * m[c][j];
    }
  }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) inv.m[i * 4 + j] = float(m[i][j + 4]);
  return true;
}

Vec3 TransformPoint(const Matrix16& m, const Vec3& p) {
  const float* a = m.m;
  float x = p.x * a[0] + p.y * a[4] + p.z * a[8] + a[12];
  float y = p.x * a[1] + p.y * a[5] + p.z * a[9] + a[13];
  float z = p.x * a[2] + p.y * a[6] + p.z * a[10] + a[14];
  float w = p.x * a[3] + p.y * a[7] + p.z * a[11] + a[15];
  if (w != 1.f && w != 0.f) return {x / w, y / w, z / w};
  return {x, y, z};
}

Vec3 TransformVector(const Matrix16& m, const Vec3& v) {
  const float* a = m.m;
  return {v.x * a[0] + v.y * a[4] + v.z * a[8], v.x * a[1] + v.y * a[5] + v.z * a[9],
          v.x * a[2] + v.y * a[6] + v.z * a[10]};
}

Vec3 TransformNormal(const Matrix16& inv, const Vec3& n) {
  // Normals transform by the inverse transpose: n' = M^-T n, i.e. with row
  // vectors n' = n * (M^-1)^T.
  const float* a = inv.m;
  return {n.x * a[0] + n.y * a[1] + n.z * a[2], n.x * a[4] + n.y * a[5] + n.z * a[6],
          n.x * a[8] + n.y * a[9] + n.z * a[10]};
}

namespace {

Vec3 HsvToRgb(const Vec3& c) {
  float h = c.x, s = c.y, v = c.z;
  if (s <= 0) return {v, v, v};
  h = (h - std::floor(h)) * 6.f;
  int i = std::clamp(FloorToInt(h), 0, 5);  // NaN/inf hue: red sector, not UB
  float f = h - float(i), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}
Vec3 RgbToHsv(const Vec3& c) {
  float mx = std::max({c.x, c.y, c.z}), mn = std::min({c.x, c.y, c.z});
  float v = mx, d = mx - mn;
  float s = mx > 0 ? d / mx : 0;
  if (s <= 0) return {0, 0, v};
  float h;
  if (c.x == mx) h = (c.y - c.z) / d;
  else if (c.y == mx) h = 2 + (c.z - c.x) / d;
  else h = 4 + (c.x - c.y) / d;
  h /= 6;
  if (h < 0) h += 1;
  return {h, s, v};
}
float HslValue(float n1, float n2, float h) {
  h -= std::floor(h);
  if (h < 1.f / 6) return n1 + (n2 - n1) * h * 6;
  if (h < 0.5f) return n2;
  if (h < 2.f / 3) return n1 + (n2 - n1) * (2.f / 3 - h) * 6;
  return n1;
}
Vec3 HslToRgb(const Vec3& c) {
  float h = c.x, s = c.y, l = c.z;
  if (s <= 0) return {l, l, l};
  float m2 = l <= 0.5f ? l * (1 + s) : l + s - l * s, m1 = 2 * l - m2;
  return {HslValue(m1, m2, h + 1.f / 3), HslValue(m1, m2, h), HslValue(m1, m2, h - 1.f / 3)};
}
Vec3 RgbToHsl(const Vec3& c) {
  float mx = std::max({c.x, c.y, c.z}), mn = std::min({c.x, c.y, c.z});
  float l = (mx + mn) / 2;
  if (mx == mn) return {0, 0, l};
  float d = mx - mn;
  float s = l <= 0.5f ? d / (mx + mn) : d / (2 - mx - mn);
  float h = RgbToHsv(c).x;
  return {h, s, l};
}
// Linear Rec.709 primaries, D65 white.
const float kRgbToXyz[9] = {0.412453f, 0.357580f, 0.180423f, 0.212671f, 0.715160f,
                            0.072169f, 0.019334f, 0.119193f, 0.950227f};
const float kXyzToRgb[9] = {3.240479f, -1.537150f, -0.498535f, -0.969256f, 1.875992f,
                            0.041556f, 0.055648f, -0.204043f, 1.057311f};
Vec3 Mul3(const float* m, const Vec3& c) {
  return {m[0] * c.x + m[1] * c.y + m[2] * c.z, m[3] * c.x + m[4] * c.y + m[5] * c.z,
          m[6] * c.x + m[7] * c.y + m[8] * c.z};
}
// YIQ (NTSC).
const float kRgbToYiq[9] = {0.299f, 0.587f, 0.114f, 0.596f, -0.274f, -0.322f,
                            0.211f, -0.523f, 0.312f};
const float kYiqToRgb[9] = {1.0f, 0.956f, 0.621f, 1.0f, -0.272f, -0.647f, 1.0f, -1.106f, 1.703f};

}  // namespace

bool ColorToRgb(const std::string& space, const Vec3& c, Vec3& rgb) {
  if (space == "rgb") rgb = c;
  else if (space == "hsv") rgb = HsvToRgb(c);
  else if (space == "hsl") rgb = HslToRgb(c);
  else if (space == "xyz" || space == "XYZ") rgb = Mul3(kXyzToRgb, c);
  else if (space == "yiq") rgb = Mul3(kYiqToRgb, c);
  else if (space == "xyY") {
    float Y = c.z;
    Vec3 xyz = c.y > 0 ? Vec3(c.x * Y / c.y, Y, (1 - c.x - c.y) * Y / c.y) : Vec3(0);
    rgb = Mul3(kXyzToRgb, xyz);
  } else {
    return false;
  }
  return true;
}

bool ColorFromRgb(const std::string& space, const Vec3& rgb, Vec3& c) {
  if (space == "rgb") c = rgb;
  else if (space == "hsv") c = RgbToHsv(rgb);
  else if (space == "hsl") c = RgbToHsl(rgb);
  else if (space == "xyz" || space == "XYZ") c = Mul3(kRgbToXyz, rgb);
  else if (space == "yiq") c = Mul3(kRgbToYiq, rgb);
  else if (space == "xyY") {
    Vec3 xyz = Mul3(kRgbToXyz, rgb);
    float s = xyz.x + xyz.y + xyz.z;
    c = s > 0 ? Vec3(xyz.x / s, xyz.y / s, xyz.y) : Vec3(0);
  } else {
    return false;
  }
  return true;
}

// Gradient noise: a hashed unit gradient at every lattice point, blended with
// the quintic fade. Returns values in [0,1] centred on 0.5, as RSL's noise().
uint32_t HashInts(int32_t x, int32_t y, int32_t z, int32_t w) {
  uint32_t h = uint32_t(x) * 0x8da6b343u ^ uint32_t(y) * 0xd8163841u ^
               uint32_t(z) * 0xcb1ab31fu ^ uint32_t(w) * 0x165667b1u;
  h ^= h >> 15;
  h *= 0x2c1b3c6du;
  h ^= h >> 12;
  h *= 0x297a2d39u;
  h ^= h >> 15;
  return h;
}

namespace {

uint32_t Hash(int32_t x, int32_t y, int32_t z, int32_t w) { return HashInts(x, y, z, w); }
float Fade(float t) { return t * t * t * (t * (t * 6 - 15) + 10); }
// Gradient from the hash: one of 32 directions spread over the 4-cube edges.
float Grad(uint32_t h, float x, float y, float z, float w) {
  const float g[4] = {(h & 1) ? 1.f : -1.f, (h & 2) ? 1.f : -1.f, (h & 4) ? 1.f : -1.f,
                      (h & 8) ? 1.f : -1.f};
  const int zero = int((h >> 4) % 4);  // drop one axis: edge midpoints of a 4-cube
  const float d[4] = {x, y, z, w};
  float s = 0;
  for (int k = 0; k < 4; ++k)
    if (k != zero) s += g[k] * d[k];
  return s;
}

float Noise4Raw(float x, float y, float z, float w) {
  int xi = FloorToInt(x), yi = FloorToInt(y), zi = FloorToInt(z), wi = FloorToInt(w);
  float xf = x - float(xi), yf = y - float(yi), zf = z - float(zi), wf = w - float(wi);
  float u = Fade(xf), v = Fade(yf), s = Fade(zf), t = Fade(wf);
  float acc[2];
  for (int dw = 0; dw < 2; ++dw) {
    float zs[2];
    for (int dz = 0; dz < 2; ++dz) {
      float ys[2];
      for (int dy = 0; dy < 2; ++dy) {
        float a = Grad(Hash(xi, yi + dy, zi + dz, wi + dw), xf, yf - dy, zf - dz, wf - dw);
        float b = Grad(Hash(xi + 1, yi + dy, zi + dz, wi + dw), xf - 1, yf - dy, zf - dz, wf - dw);
        ys[dy] = a + u * (b - a);
      }
      zs[dz] = ys[0] + v * (ys[1] - ys[0]);
    }
    acc[dw] = zs[0] + s * (zs[1] - zs[0]);
  }
  float n = acc[0] + t * (acc[1] - acc[0]);
  // Gradients have three unit components: |n| stays below about 1.5.
  return std::clamp(0.5f + 0.35f * n, 0.f, 1.f);
}

}  // namespace

float Noise1(float x) { return Noise4Raw(x, 0.31f, 0.17f, 0.73f); }
float Noise3(const Vec3& p) { return Noise4Raw(p.x, p.y, p.z, 0.29f); }
float Noise4(const Vec3& p, float t) { return Noise4Raw(p.x, p.y, p.z, t); }

}  // namespace shl::sl
