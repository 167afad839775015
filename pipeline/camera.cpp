#include "pipeline/camera.h"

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
  if (!(nearClip > 0 && farClip > nearClip)) return MakeError("camera: need 0 < near < far");
  return {};
}

PtcCamera BakeCamera::Camera() const {
  return PtcCamera::LookAt(DVec3(from), DVec3(at), DVec3(up), fovDegrees, width, height, nearClip, farClip);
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
        b.ptr == text.data() + text.size()) {
      // The format is right; say so when only the size is not.
      if (r[0] > 0 && r[1] > 0 && r[0] <= 65536 && r[1] <= 65536) return r;
      return MakeError(what + " " + text + ": width and height must be in 1..65536");
    }
  }
  return MakeError(what + ": expected WIDTHxHEIGHT (e.g. 640x480), got '" + text + "'");
}

}  // namespace shl
