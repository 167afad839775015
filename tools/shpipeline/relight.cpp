#include "tools/shpipeline/relight.h"

#include <charconv>

#include "shadeops/sh/basis.h"
#include "shadeops/sh/projection.h"
#include "shadeops/sh/rotation.h"
#include "tools/shpipeline/camera.h"
#include "util/parallel.h"

namespace shl {

namespace {
bool ParseFloatField(const std::string& s, float& out) {
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return !s.empty() && ec == std::errc() && ptr == s.data() + s.size() && std::isfinite(out);
}
}  // namespace

Expected<LightSpec> ParseLight(const std::string& text) {
  const std::string what = "--light '" + text + "'";
  const size_t colon = text.find(':');
  if (colon == std::string::npos)
    return MakeError(what + ": expected dir:x,y,z[:intensity] or env:map.exr[:degrees]");
  const std::string kind = text.substr(0, colon), rest = text.substr(colon + 1);
  LightSpec l;
  if (kind == "dir") {
    const size_t c2 = rest.find(':');
    auto d = ParseVec3(rest.substr(0, c2), what);
    if (!d) return d.status();
    if (glm::length(*d) < 1e-20f) return MakeError(what + ": the direction is zero");
    l.kind = LightSpec::Kind::Directional;
    l.direction = glm::normalize(*d);
    if (c2 != std::string::npos && !ParseFloatField(rest.substr(c2 + 1), l.intensity))
      return MakeError(what + ": intensity '" + rest.substr(c2 + 1) + "' is not a finite number");
    return l;
  }
  if (kind == "env") {
    l.kind = LightSpec::Kind::Environment;
    // The rotation is whatever follows the last ':' if it is a number, so
    // paths with colons still work without one.
    const size_t c2 = rest.rfind(':');
    float degrees = 0;
    if (c2 != std::string::npos && ParseFloatField(rest.substr(c2 + 1), degrees)) {
      l.path = rest.substr(0, c2);
      l.rotationDegrees = degrees;
    } else {
      l.path = rest;
    }
    if (l.path.empty()) return MakeError(what + ": missing map file");
    return l;
  }
  return MakeError(what + ": unknown light kind '" + kind + "' (dir, env)");
}

Expected<std::vector<Vec3>> ReprojectRgb(int bands, const std::vector<Vec3>& world, const Mat3& frameToWorld) {
  const DMat3 m(frameToWorld);
  std::vector<Vec3> out(world.size(), Vec3(0.0f));
  std::vector<double> c(world.size());
  for (int ch = 0; ch < 3; ++ch) {
    for (size_t i = 0; i < world.size(); ++i) c[i] = world[i][ch];
    // The integrand is band-limited (a polynomial of degree < bands) when m is
    // orthogonal; Gauss-Legendre of order 2*bands integrates its products
    // with the basis exactly.
    auto projected = ShProjectFunction(
        bands, [&](const DVec3& w) { return ShReconstruct(bands, c.data(), glm::normalize(m * w)); }, 2 * bands + 2);
    if (!projected) return projected.status();
    for (size_t i = 0; i < world.size(); ++i) out[i][ch] = float((*projected)[i]);
  }
  return out;
}

Expected<RelightBasis> MakeRelightBasis(const std::vector<LightSpec>& lights, int bands, const Mat3& worldToFrame,
                                        MapUp mapUp) {
  if (lights.empty()) return MakeError("no --light given");
  const int nc = bands * bands;
  RelightBasis b;
  b.bands = bands;
  b.directional.assign(static_cast<size_t>(nc), 0.0f);
  b.environment.assign(static_cast<size_t>(nc), Vec3(0.0f));
  const Mat3 frameToWorld = glm::inverse(worldToFrame);
  // Map space -> world: identity for z-up worlds; for y-up worlds map +z goes
  // to +y, map +x to +x, map +y to -z (a rotation).
  Mat3 worldFromMap(1.0f);
  if (mapUp == MapUp::Y) worldFromMap = Mat3(Vec3(1, 0, 0), Vec3(0, 0, -1), Vec3(0, 1, 0));
  std::vector<float> y(static_cast<size_t>(nc));
  for (const LightSpec& l : lights) {
    if (l.kind == LightSpec::Kind::Directional) {
      const Vec3 d = glm::normalize(worldToFrame * l.direction);
      ShEvalGeneric(bands, d, y.data());
      for (int i = 0; i < nc; ++i) b.directional[i] += l.intensity * y[i];
      b.hasDirectional = true;
    } else {
      auto sh = ProjectLatLongFile(l.path, bands);
      if (!sh) return sh.status();
      std::vector<Vec3> c = sh->coefficients;
      if (l.rotationDegrees != 0) {
        std::vector<float> in(static_cast<size_t>(nc)), out(static_cast<size_t>(nc));
        for (int ch = 0; ch < 3; ++ch) {
          for (int i = 0; i < nc; ++i) in[i] = c[i][ch];
          ShRotateZ(bands, glm::radians(double(l.rotationDegrees)), in.data(), out.data());
          for (int i = 0; i < nc; ++i) c[i][ch] = out[i];
        }
      }
      // Into the bake frame: frame -> world -> map.
      auto framed = ReprojectRgb(bands, c, glm::transpose(worldFromMap) * frameToWorld);
      if (!framed) return framed.status();
      for (int i = 0; i < nc; ++i) b.environment[i] += (*framed)[i];
      b.hasEnvironment = true;
    }
  }
  return b;
}

void Relight(const RelightBasis& basis, const float* coefficients, size_t n, float* unoccluded, Vec3* irradiance) {
  const size_t nc = size_t(basis.bands) * size_t(basis.bands);
  ParallelFor(0, int64_t(n), 16384, [&](int64_t b, int64_t e) {
    for (int64_t p = b; p < e; ++p) {
      const float* c = coefficients + size_t(p) * nc;
      if (basis.hasDirectional && unoccluded) {
        float s = 0;
        for (size_t i = 0; i < nc; ++i) s += c[i] * basis.directional[i];
        unoccluded[p] = s;
      }
      if (basis.hasEnvironment && irradiance) {
        Vec3 s(0.0f);
        for (size_t i = 0; i < nc; ++i) s += c[i] * basis.environment[i];
        irradiance[p] = s;
      }
    }
  });
}

}  // namespace shl
