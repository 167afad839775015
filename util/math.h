// Small math vocabulary shared by all modules (GLM underneath).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include <glm/glm.hpp>

namespace shl {

using Vec2 = glm::vec2;
using Vec3 = glm::vec3;
using Vec4 = glm::vec4;
using Mat3 = glm::mat3;
using Mat4 = glm::mat4;
using DVec3 = glm::dvec3;
using DMat3 = glm::dmat3;
using DMat4 = glm::dmat4;

inline constexpr double kPi = std::numbers::pi;
inline constexpr float kPiF = std::numbers::pi_v<float>;

// True when v has finite components and |v| is within tol of 1.
template <typename V>
inline bool IsUnit(const V& v, double tol = 1e-3) {
  const double len2 = double(glm::dot(v, v));
  return std::isfinite(len2) && std::abs(len2 - 1.0) <= 2 * tol;
}

template <typename V>
inline bool IsFinite(const V& v) {
  for (int i = 0; i < V::length(); ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

// Spherical coordinates in the thesis' convention: theta from +z, phi from +x
// towards +y; x = sin(theta)cos(phi), y = sin(theta)sin(phi), z = cos(theta).
inline DVec3 DirectionFromSpherical(double theta, double phi) {
  const double s = std::sin(theta);
  return {s * std::cos(phi), s * std::sin(phi), std::cos(theta)};
}
// Inverse of DirectionFromSpherical; phi in [0, 2pi).
inline void SphericalFromDirection(const DVec3& d, double& theta, double& phi) {
  theta = std::acos(std::clamp(d.z, -1.0, 1.0));
  phi = std::atan2(d.y, d.x);
  if (phi < 0) phi += 2 * kPi;
}

}  // namespace shl
