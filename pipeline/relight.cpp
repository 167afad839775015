#include "pipeline/relight.h"

#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "shadeops/sh/basis.h"
#include "shadeops/sh/projection.h"
#include "shadeops/sh/rotation.h"
#include "pipeline/camera.h"
#include "pipeline/dominantlight.h"
#include "util/filecheck.h"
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
  if (kind == "env" || kind == "sh") {
    l.kind = kind == "env" ? LightSpec::Kind::Environment : LightSpec::Kind::Coefficients;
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
  return MakeError(what + ": unknown light kind '" + kind + "' (dir, env, sh)");
}

namespace {

// A strict reader for the one JSON shape shenv writes. Whitespace anywhere,
// keys in any order, unknown keys with number or string values skipped.
class JsonCursor {
 public:
  JsonCursor(const std::string& text, const std::string& name) : s_(text), name_(name) {}
  void Skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool Peek(char c) {
    Skip();
    return pos_ < s_.size() && s_[pos_] == c;
  }
  Status Expect(char c) {
    if (!Peek(c)) return Fail(std::string("expected '") + c + "'");
    ++pos_;
    return {};
  }
  // JSON escapes are honoured so a quoted path in another key (shfit's
  // "source") does not end the string early; \uXXXX is kept verbatim.
  Expected<std::string> String() {
    if (Status st = Expect('"'); !st) return st;
    std::string out;
    while (pos_ < s_.size() && s_[pos_] != '"') {
      char c = s_[pos_++];
      if (c == '\\') {
        if (pos_ == s_.size()) break;
        const char e = s_[pos_++];
        c = e == 'n' ? '\n' : e == 't' ? '\t' : e == 'r' ? '\r' : e == 'b' ? '\b' : e == 'f' ? '\f' : e;
        if (e == 'u') out += '\\';
      }
      out += c;
    }
    if (pos_ >= s_.size()) return Fail("unterminated string");
    ++pos_;
    return out;
  }
  Expected<double> Number() {
    Skip();
    double v = 0;
    auto [ptr, ec] = std::from_chars(s_.data() + pos_, s_.data() + s_.size(), v);
    if (ec != std::errc() || !std::isfinite(v)) return Fail("expected a finite number");
    pos_ = size_t(ptr - s_.data());
    return v;
  }
  // Coefficients are kept as floats: 1e39 is an error where it starts.
  Expected<float> Float() {
    Skip();
    const size_t start = pos_;
    auto v = Number();
    if (!v) return v.status();
    if (!std::isfinite(float(*v))) {
      pos_ = start;
      return Fail("number beyond the float range");
    }
    return float(*v);
  }
  Error Fail(const std::string& what) const {
    return MakeError(name_ + ": byte " + std::to_string(pos_) + ": " + what);
  }
  bool AtEnd() {
    Skip();
    return pos_ == s_.size();
  }

 private:
  const std::string& s_;
  const std::string& name_;
  size_t pos_ = 0;
};

}  // namespace

Expected<ShRgb> ReadShJson(const std::string& path) {
  if (Status s = CheckRegularFile(path); !s) return Error{s.message()};  // read whole
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(path + ": cannot open: " + std::strerror(errno));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  JsonCursor j(text, path);
  ShRgb sh;
  bool haveCoefficients = false;
  if (Status st = j.Expect('{'); !st) return st;
  while (!j.Peek('}')) {
    auto key = j.String();
    if (!key) return key.status();
    if (Status st = j.Expect(':'); !st) return st;
    if (*key == "bands") {
      auto b = j.Number();
      if (!b) return b.status();
      if (*b < 1 || *b > kShMaxBands || *b != std::floor(*b)) return j.Fail("bands must be an integer in 1..32");
      sh.bands = int(*b);
    } else if (*key == "coefficients") {
      if (Status st = j.Expect('['); !st) return st;
      while (!j.Peek(']')) {
        if (Status st = j.Expect('['); !st) return st;
        Vec3 c;
        for (int k = 0; k < 3; ++k) {
          if (k && !j.Expect(',').ok()) return j.Fail("expected ',' between r, g, b");
          auto v = j.Float();
          if (!v) return v.status();
          c[k] = *v;
        }
        if (Status st = j.Expect(']'); !st) return st;
        sh.coefficients.push_back(c);
        if (sh.coefficients.size() > size_t(kShMaxBands * kShMaxBands)) return j.Fail("too many coefficients");
        if (!j.Peek(']') && !j.Expect(',').ok()) return j.Fail("expected ',' or ']'");
      }
      if (Status st = j.Expect(']'); !st) return st;
      haveCoefficients = true;
    } else if (*key == "frame") {
      // shenv and `shfit --frame map` write "map"; a missing key is the map
      // frame too.  Lighting left in a photographed ball's camera frame
      // would silently light the cloud from the wrong side.
      auto frame = j.String();
      if (!frame) return frame.status();
      if (*frame == "camera") return j.Fail("the lighting is in the ball's camera frame; refit with shfit --frame map");
      if (*frame != "map") return j.Fail("unknown frame \"" + *frame + "\" (expected \"map\")");
    } else if (j.Peek('"')) {
      if (auto v = j.String(); !v) return v.status();
    } else if (auto v = j.Number(); !v) {
      return v.status();
    }
    if (!j.Peek('}') && !j.Expect(',').ok()) return j.Fail("expected ',' or '}'");
  }
  if (Status st = j.Expect('}'); !st) return st;
  if (!j.AtEnd()) return j.Fail("trailing characters after the object");
  if (!haveCoefficients || sh.bands == 0) return MakeError(path + ": needs \"bands\" and \"coefficients\"");
  if (sh.coefficients.size() != size_t(sh.bands * sh.bands))
    return MakeError(path + ": " + std::to_string(sh.coefficients.size()) + " coefficients for " +
                     std::to_string(sh.bands) + " bands (need " + std::to_string(sh.bands * sh.bands) + ")");
  return sh;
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

namespace {

struct SplitSun {
  bool split = false;  // false: the sun's share was below sunMinShare, `sky` is the whole map
  double share = 0;    // DominantLight::share
  RelightBasis::TracedLight light;
  ShRgb sky;
};

// The env: light's map with its sun split off: the sky's SH in map space
// (turned later with the rest) and the sun as a world-space traced light.
Expected<SplitSun> SplitSunLight(const LightSpec& l, int bands, LatLongLayout layout, const Mat3& worldFromMap) {
  auto map = ReadImage(l.path);
  if (!map) return MakeError(map.message());
  // The split changes the map in place; keep the whole one in case the sun
  // turns out not to be dominant.
  Image whole = l.sunMinShare > 0 ? *map : Image();
  auto sun = SplitDominantLight(*map, layout, l.sunConeDegrees, l.path);
  if (!sun) return sun.status();
  SplitSun out;
  out.share = sun->share;
  out.split = sun->share >= l.sunMinShare;
  auto sky = ProjectLatLong(out.split ? *map : whole, bands, ShWindow::None, l.path, layout);
  if (!sky) return sky.status();
  out.sky = std::move(*sky);
  if (!out.split) return out;
  // ShRotateZ turns a feature at d to Rz(angle) d; the sun turns with it.
  const double a = glm::radians(double(l.rotationDegrees)), c = std::cos(a), s = std::sin(a);
  auto toWorld = [&](const DVec3& d) {
    return glm::normalize(worldFromMap * Vec3(DVec3(c * d.x - s * d.y, s * d.x + c * d.y, d.z)));
  };
  out.light.direction = toWorld(sun->direction);
  for (const DVec3& d : sun->samples) out.light.samples.push_back(toWorld(d));
  out.light.intensity = sun->intensity;
  return out;
}

}  // namespace

Expected<RelightBasis> MakeRelightBasis(const std::vector<LightSpec>& lights, int bands, const Mat3& worldToFrame,
                                        MapUp mapUp, LatLongLayout layout, ShWindow window) {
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
      Expected<ShRgb> sh = Error{};
      if (l.kind == LightSpec::Kind::Environment && l.traceSun) {
        auto sun = SplitSunLight(l, bands, layout, worldFromMap);
        if (!sun) return sun.status();
        if (sun->split) b.traced.push_back(sun->light);
        b.sunShares.push_back(sun->share);
        sh = std::move(sun->sky);
      } else {
        sh = l.kind == LightSpec::Kind::Environment ? ProjectLatLongFile(l.path, bands, ShWindow::None, layout)
                                                    : ReadShJson(l.path);
      }
      if (!sh) return sh.status();
      // Fewer bands than the bake: the missing ones are zero; more: truncated.
      std::vector<Vec3> c(static_cast<size_t>(nc), Vec3(0.0f));
      for (int i = 0; i < nc && i < int(sh->coefficients.size()); ++i) c[i] = sh->coefficients[i];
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
    // Turning or summing lights near the float maximum can overflow.
    for (int i = 0; i < nc; ++i)
      if (!std::isfinite(b.directional[i]) || !IsFinite(b.environment[i]))
        return MakeError((l.path.empty() ? "--light " + std::to_string(&l - lights.data() + 1) + " (dir:)" : l.path) +
                         ": SH coefficient " + std::to_string(i) +
                         " of the summed lights in the bake frame is beyond the float range");
  }
  // The window damps the ringing of the truncated environment (the product
  // with the transfer is then the windowed product).
  ShApplyWindow(window, bands, &b.environment[0].x, 3);
  if (!b.traced.empty()) b.hasEnvironment = true;
  return b;
}

Status Relight(const RelightBasis& basis, const float* coefficients, size_t n, float* unoccluded,
               Vec3* irradiance) {
  const size_t nc = size_t(basis.bands) * size_t(basis.bands);
  // The first point whose result does not fit a float, over all workers.
  std::atomic<size_t> firstBad{n};
  ParallelFor(0, int64_t(n), 16384, [&](int64_t b, int64_t e) {
    for (int64_t p = b; p < e; ++p) {
      const float* c = coefficients + size_t(p) * nc;
      bool finite = true;
      if (basis.hasDirectional && unoccluded) {
        double s = 0;
        for (size_t i = 0; i < nc; ++i) s += double(c[i]) * basis.directional[i];
        unoccluded[p] = float(s);
        finite = std::isfinite(unoccluded[p]);
      }
      if (basis.hasEnvironment && irradiance) {
        DVec3 s(0.0);
        for (size_t i = 0; i < nc; ++i) s += double(c[i]) * DVec3(basis.environment[i]);
        irradiance[p] = Vec3(s);
        finite = finite && IsFinite(irradiance[p]);
      }
      if (!finite) {
        size_t seen = firstBad.load();
        while (size_t(p) < seen && !firstBad.compare_exchange_weak(seen, size_t(p))) {
        }
        return;
      }
    }
  });
  if (firstBad.load() < n)
    return MakeError("point " + std::to_string(firstBad.load()) + ": the relit value is beyond the float range");
  return {};
}

Status TraceLights(const RelightBasis& basis, const Scene& occluders, std::span<const Vec3> positions,
                   std::span<const Vec3> normals, std::span<const float> radii, bool diffuse, Vec3* irradiance) {
  const size_t n = positions.size();
  if (normals.size() != n || radii.size() != n) return MakeError("trace lights: positions, normals and radii differ in count");
  if (basis.traced.empty()) return {};
  if (!irradiance) return MakeError("trace lights: no irradiance output");
  ParallelFor(0, int64_t(n), 4096, [&](int64_t b, int64_t e) {
    std::vector<Ray> rays(size_t(e - b));
    for (const RelightBasis::TracedLight& l : basis.traced) {
      const std::span<const Vec3> directions = l.samples.empty() ? std::span<const Vec3>(&l.direction, 1)
                                                                 : std::span<const Vec3>(l.samples);
      const Vec3 share = l.intensity / float(directions.size());
      for (const Vec3& dir : directions) {
        for (int64_t p = b; p < e; ++p)
          rays[size_t(p - b)].Set(positions[p], dir, radii[p], std::numeric_limits<float>::infinity());
        occluders.Occluded(std::span<Ray>(rays));
        for (int64_t p = b; p < e; ++p) {
          if (rays[size_t(p - b)].Blocked()) continue;
          const float cosine = diffuse ? std::max(0.0f, glm::dot(glm::normalize(normals[p]), dir)) : 1.0f;
          irradiance[p] += share * cosine;
        }
      }
    }
  });
  return {};
}

}  // namespace shl
