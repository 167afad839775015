// 4x4 transforms in RenderMan's row-vector convention (p' = p * M, the
// translation in elements 12..14), held in double so long chains of
// Translate/Rotate/Scale do not drift. Names follow "cameraFromObject".
#pragma once

#include <array>
#include <cmath>

#include "renderer/ri/target.h"
#include "renderer/sl/vm.h"
#include "util/math.h"

namespace shl::reyes {

struct Xform {
  std::array<double, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

  static Xform FromRi(const ri::Matrix& r) {
    Xform x;
    for (int i = 0; i < 16; ++i) x.m[size_t(i)] = r[size_t(i)];
    return x;
  }
  double operator()(int row, int col) const { return m[size_t(row * 4 + col)]; }
  double& operator()(int row, int col) { return m[size_t(row * 4 + col)]; }

  // (*this) then b: p * (*this) * b.
  Xform Then(const Xform& b) const {
    Xform r;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        double s = 0;
        for (int k = 0; k < 4; ++k) s += (*this)(i, k) * b(k, j);
        r(i, j) = s;
      }
    return r;
  }
  DVec3 Point(const DVec3& p) const {
    const double x = p.x * m[0] + p.y * m[4] + p.z * m[8] + m[12];
    const double y = p.x * m[1] + p.y * m[5] + p.z * m[9] + m[13];
    const double z = p.x * m[2] + p.y * m[6] + p.z * m[10] + m[14];
    const double w = p.x * m[3] + p.y * m[7] + p.z * m[11] + m[15];
    return w == 1.0 || w == 0.0 ? DVec3(x, y, z) : DVec3(x / w, y / w, z / w);
  }
  DVec3 Vector(const DVec3& v) const {
    return {v.x * m[0] + v.y * m[4] + v.z * m[8], v.x * m[1] + v.y * m[5] + v.z * m[9],
            v.x * m[2] + v.y * m[6] + v.z * m[10]};
  }
  // Normals go through the inverse transpose: pass the inverse of the point transform.
  static DVec3 Normal(const Xform& inverse, const DVec3& n) {
    const auto& a = inverse.m;
    return {a[0] * n.x + a[1] * n.y + a[2] * n.z, a[4] * n.x + a[5] * n.y + a[6] * n.z,
            a[8] * n.x + a[9] * n.y + a[10] * n.z};
  }
  double Det3() const {
    return m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
           m[2] * (m[4] * m[9] - m[5] * m[8]);
  }
  Xform Inverse() const {
    // glm is column-major with column vectors; our row-vector matrix read
    // column-major is exactly its transpose, and inverse commutes with it.
    DMat4 g;
    for (int i = 0; i < 16; ++i) g[i / 4][i % 4] = m[size_t(i)];
    const DMat4 inv = glm::inverse(g);
    Xform r;
    for (int i = 0; i < 16; ++i) r.m[size_t(i)] = inv[i / 4][i % 4];
    return r;
  }
  sl::Matrix16 ToSl() const {
    sl::Matrix16 s;
    for (int i = 0; i < 16; ++i) s.m[i] = float(m[size_t(i)]);
    return s;
  }

  static Xform Translate(double x, double y, double z) {
    Xform t;
    t.m[12] = x, t.m[13] = y, t.m[14] = z;
    return t;
  }
  static Xform Scale(double x, double y, double z) {
    Xform t;
    t.m[0] = x, t.m[5] = y, t.m[10] = z;
    return t;
  }
  // Rotation by angle degrees about axis, as RiRotate (right-handed about the
  // axis in the row-vector convention, like every RenderMan renderer).
  static Xform Rotate(double degrees, DVec3 axis) {
    Xform r;
    const double len = glm::length(axis);
    if (len == 0) return r;
    axis /= len;
    const double a = degrees * kPi / 180, c = std::cos(a), s = std::sin(a), t = 1 - c;
    const double x = axis.x, y = axis.y, z = axis.z;
    // Rows are the images of the basis vectors.
    r(0, 0) = t * x * x + c, r(0, 1) = t * x * y + s * z, r(0, 2) = t * x * z - s * y;
    r(1, 0) = t * x * y - s * z, r(1, 1) = t * y * y + c, r(1, 2) = t * y * z + s * x;
    r(2, 0) = t * x * z + s * y, r(2, 1) = t * y * z - s * x, r(2, 2) = t * z * z + c;
    return r;
  }
};

}  // namespace shl::reyes
