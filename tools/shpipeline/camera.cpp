#include "tools/shpipeline/camera.h"

#include <charconv>
#include <cstring>

#include <glm/gtc/type_ptr.hpp>

namespace shl {

Status BakeCamera::Validate() const {
  if (!IsFinite(from) || !IsFinite(at) || !IsFinite(up)) return MakeError("camera: non-finite vector");
  const Vec3 f = at - from;
  if (glm::length(f) <= 0) return MakeError("camera: look-from and look-at coincide");
  if (glm::length(glm::cross(glm::normalize(f), up)) < 1e-6f)
    return MakeError("camera: up vector is parallel to the viewing direction");
  if (!(fovDegrees > 0 && fovDegrees < 180)) return MakeError("camera: fov must be in (0, 180) degrees");
  if (width <= 0 || height <= 0) return MakeError("camera: resolution must be positive");
  if (!(pixelAspect > 0)) return MakeError("camera: pixel aspect must be positive");
  if (!(nearClip > 0 && farClip > nearClip)) return MakeError("camera: need 0 < near < far");
  return {};
}

Mat4 BakeCamera::WorldToEye() const {
  const Vec3 f = glm::normalize(at - from);
  // Left-handed camera: right = f x up (so +x is to the right on screen).
  const Vec3 r = glm::normalize(glm::cross(f, up));
  const Vec3 u = glm::cross(r, f);
  Mat4 m(1.0f);
  for (int c = 0; c < 3; ++c) {
    m[c][0] = r[c];
    m[c][1] = u[c];
    m[c][2] = f[c];
  }
  m[3][0] = -glm::dot(r, from);
  m[3][1] = -glm::dot(u, from);
  m[3][2] = -glm::dot(f, from);
  return m;
}

Mat4 BakeCamera::EyeToNdc() const {
  const float t = std::tan(glm::radians(fovDegrees) * 0.5f);
  const float aspect = float(width) * pixelAspect / float(height);
  // Screen window [-sx, sx] x [-sy, sy], the shorter side spanning [-1, 1].
  const float sx = aspect >= 1 ? aspect : 1.0f;
  const float sy = aspect >= 1 ? 1.0f : 1.0f / aspect;
  Mat4 m(0.0f);  // m[column][row]
  // ndc.x = (x / (z t) + sx) / (2 sx), ndc.y = (sy - y / (z t)) / (2 sy), w = z.
  m[0][0] = 1.0f / (2 * sx * t);
  m[2][0] = 0.5f;
  m[1][1] = -1.0f / (2 * sy * t);
  m[2][1] = 0.5f;
  m[2][2] = farClip / (farClip - nearClip);
  m[3][2] = -nearClip * farClip / (farClip - nearClip);
  m[2][3] = 1.0f;
  return m;
}

bool BakeCamera::Sees(const Vec3& p, float margin) const {
  const Vec4 e = WorldToEye() * Vec4(p, 1.0f);
  if (e.z < nearClip || e.z > farClip) return false;
  const Vec4 n = EyeToNdc() * e;
  const float x = n.x / n.w, y = n.y / n.w;
  return x >= -margin && x <= 1 + margin && y >= -margin && y <= 1 + margin;
}

std::array<float, 16> ToPtcMatrix(const Mat4& m) {
  std::array<float, 16> out;
  std::memcpy(out.data(), glm::value_ptr(m), sizeof(out));
  return out;
}

Mat4 FromPtcMatrix(const std::array<float, 16>& m) { return glm::make_mat4(m.data()); }

namespace {
bool ParseFloat(std::string_view s, float& out) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size() && std::isfinite(out);
}
}  // namespace

Expected<Vec3> ParseVec3(const std::string& text, const std::string& what) {
  Vec3 v;
  size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const size_t comma = text.find(',', start);
    const bool last = i == 2;
    if (last != (comma == std::string::npos))
      return MakeError(what + ": expected three comma-separated numbers x,y,z, got '" + text + "'");
    const std::string part = text.substr(start, last ? std::string::npos : comma - start);
    if (!ParseFloat(part, v[i])) return MakeError(what + ": '" + part + "' is not a finite number");
    start = comma + 1;
  }
  return v;
}

Expected<std::array<int, 2>> ParseResolution(const std::string& text, const std::string& what) {
  const size_t x = text.find_first_of("xX");
  std::array<int, 2> r{0, 0};
  if (x != std::string::npos) {
    auto a = std::from_chars(text.data(), text.data() + x, r[0]);
    auto b = std::from_chars(text.data() + x + 1, text.data() + text.size(), r[1]);
    if (a.ec == std::errc() && a.ptr == text.data() + x && b.ec == std::errc() &&
        b.ptr == text.data() + text.size() && r[0] > 0 && r[1] > 0 && r[0] <= 65536 && r[1] <= 65536)
      return r;
  }
  return MakeError(what + ": expected WIDTHxHEIGHT (e.g. 640x480), got '" + text + "'");
}

}  // namespace shl
