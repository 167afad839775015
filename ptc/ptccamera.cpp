#include "ptc/ptccamera.h"

#include <glm/gtc/type_ptr.hpp>

namespace shl {

namespace {
DMat4 FromArray(const std::array<float, 16>& a) {
  DMat4 m;
  for (int i = 0; i < 16; ++i) m[i / 4][i % 4] = a[size_t(i)];
  return m;
}
void ToArray(const DMat4& m, std::array<float, 16>& a) {
  for (int i = 0; i < 16; ++i) a[size_t(i)] = float(m[i / 4][i % 4]);
}
// Row i of a column-vector matrix.
glm::dvec4 Row(const DMat4& m, int i) { return {m[0][i], m[1][i], m[2][i], m[3][i]}; }
}  // namespace

Expected<PtcCamera> PtcCamera::FromHeader(const PtcHeader& header, int width, int height) {
  PtcCamera c;
  c.worldToEye = FromArray(header.world2eye);
  c.worldToNdc = FromArray(header.world2ndc);
  const double det = glm::determinant(c.worldToEye);
  if (!std::isfinite(det) || std::abs(det) < 1e-12) return MakeError("world2eye is singular");
  c.width = width > 0 ? width : int(header.format[0]);
  c.height = height > 0 ? height : int(header.format[1]);
  if (c.width <= 0 || c.height <= 0) return MakeError("the cloud's format has no resolution");
  return c;
}

PtcCamera PtcCamera::LookAt(const DVec3& from, const DVec3& to, const DVec3& up, double fovDegrees, int width,
                            int height, double nearClip, double farClip) {
  // World space is right-handed (OBJ, Maya, meshtoptc, bkmview):
  // right = forward x up keeps the image unmirrored in the left-handed eye
  // space, so world2eye is a reflection (det -1), as RenderMan for Maya's.
  const DVec3 f = glm::normalize(to - from);
  DVec3 r = glm::cross(f, up);
  if (glm::dot(r, r) < 1e-20) r = glm::cross(f, std::abs(f.y) < 0.9 ? DVec3(0, 1, 0) : DVec3(1, 0, 0));
  r = glm::normalize(r);
  const DVec3 u = glm::cross(r, f);
  DMat4 w(1.0);
  for (int i = 0; i < 3; ++i) {
    w[i][0] = r[i];
    w[i][1] = u[i];
    w[i][2] = f[i];
  }
  w[3][0] = -glm::dot(r, from);
  w[3][1] = -glm::dot(u, from);
  w[3][2] = -glm::dot(f, from);

  const double t = std::tan(glm::radians(fovDegrees) / 2);
  DMat4 p(0.0);  // eye -> homogeneous screen
  p[0][0] = 1 / t;
  p[1][1] = 1 / t;
  p[2][2] = farClip / (farClip - nearClip);
  p[3][2] = -farClip * nearClip / (farClip - nearClip);
  p[2][3] = 1;
  const double aspect = double(width) / double(height);
  const double sx = aspect >= 1 ? aspect : 1, sy = aspect >= 1 ? 1 : 1 / aspect;  // screen window half sizes
  DMat4 s(1.0);  // screen -> NDC: x from [-sx, sx] to [0, 1], y from [sy, -sy] to [0, 1]
  s[0][0] = 1 / (2 * sx);
  s[3][0] = 0.5;
  s[1][1] = -1 / (2 * sy);
  s[3][1] = 0.5;

  PtcCamera c;
  c.worldToEye = w;
  c.worldToNdc = s * p * w;
  c.width = width;
  c.height = height;
  return c;
}

void PtcCamera::ToHeader(PtcHeader& header) const {
  ToArray(worldToEye, header.world2eye);
  ToArray(worldToNdc, header.world2ndc);
  header.format = {float(width), float(height), 1};
}

bool PtcCamera::Sees(const DVec3& world, double margin) const {
  const glm::dvec4 n = worldToNdc * glm::dvec4(world, 1.0);
  if (!(n.w > 0)) return false;
  const double x = n.x / n.w, y = n.y / n.w, z = n.z / n.w;
  return x >= -margin && x <= 1 + margin && y >= -margin && y <= 1 + margin && z >= 0 && z <= 1;
}

bool PtcCamera::Project(const DVec3& world, DVec3& raster) const {
  const glm::dvec4 e = worldToEye * glm::dvec4(world, 1.0);
  const glm::dvec4 n = worldToNdc * glm::dvec4(world, 1.0);
  if (!(n.w > 1e-12) || !(e.z > 0)) return false;
  raster = {n.x / n.w * width, n.y / n.w * height, e.z};
  return std::isfinite(raster.x) && std::isfinite(raster.y);
}

bool PtcCamera::Ray(double x, double y, DVec3& origin, DVec3& direction) const {
  const DMat4 eyeToWorld = glm::inverse(worldToEye);
  const DMat4 eyeToNdc = worldToNdc * eyeToWorld;
  const double u = x / width, v = y / height;
  const glm::dvec4 e0 = Row(eyeToNdc, 0), e1 = Row(eyeToNdc, 1), e3 = Row(eyeToNdc, 3);
  // The eye-space point on the plane z = c that maps to (u, v): a 2x2 linear
  // system (X - u W = 0, Y - v W = 0), valid for any projective camera.
  auto onPlane = [&](double c, DVec3& out) {
    const glm::dvec4 a = e0 - u * e3, b = e1 - v * e3;
    const double det = a.x * b.y - a.y * b.x;
    if (std::abs(det) < 1e-300) return false;
    const double ra = -(a.z * c + a.w), rb = -(b.z * c + b.w);
    out = {(ra * b.y - a.y * rb) / det, (a.x * rb - ra * b.x) / det, c};
    return true;
  };
  DVec3 p1, p2;
  if (!onPlane(1, p1) || !onPlane(2, p2)) return false;
  const DVec3 p0 = 2.0 * p1 - p2;  // on the plane z = 0: the eye for perspective cameras
  const DVec3 w0 = DVec3(eyeToWorld * glm::dvec4(p0, 1.0));
  const DVec3 w1 = DVec3(eyeToWorld * glm::dvec4(p1, 1.0));
  const DVec3 d = w1 - w0;
  const double len = glm::length(d);
  if (!(len > 0) || !std::isfinite(len)) return false;
  origin = w0;
  direction = d / len;
  return true;
}

}  // namespace shl
