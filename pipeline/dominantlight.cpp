#include "pipeline/dominantlight.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace shl {

namespace {

Vec3 Texel(const Image& map, int x, int y) {
  const float* p = map.At(x, y);
  return map.channels >= 3 ? Vec3(p[0], p[1], p[2]) : Vec3(p[0]);
}

double Luminance(const Vec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

float Median(std::vector<float>& v) {
  if (v.empty()) return 0;
  auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Calls f(x, y, direction, cos(angle to centre), solid angle) for the
// texels within twice the cone of centre (the rows it can reach; by angle,
// so the poles and the seam of phi need no special case).
template <typename F>
void ForEachTexelNear(const Image& map, LatLongLayout layout, const DVec3& centre, double coneDegrees, F&& f) {
  const int w = map.width, h = map.height;
  const double reach = glm::radians(std::min(2 * coneDegrees, 90.0));
  const double theta = std::acos(std::clamp(centre.z, -1.0, 1.0));
  const int y0 = std::max(0, int(std::floor((theta - reach) / kPi * h)) - 1);
  const int y1 = std::min(h - 1, int(std::ceil((theta + reach) / kPi * h)) + 1);
  const double cosReach = std::cos(reach);
  for (int y = y0; y <= y1; ++y) {
    const double omega = LatLongTexelSolidAngle(y, w, h);
    for (int x = 0; x < w; ++x) {
      const DVec3 d = LatLongDirection(x + 0.5, y + 0.5, w, h, layout);
      const double c = glm::dot(d, centre);
      if (c >= cosReach) f(x, y, d, c, omega);
    }
  }
}

struct Cone {
  Vec3 fill{0.0f};     // per-channel median of the ring [cone, 2 cone)
  DVec3 direction;     // excess-weighted mean direction inside the cone
};

Cone MeasureCone(const Image& map, LatLongLayout layout, const DVec3& centre, double coneDegrees) {
  const double cosCone = std::cos(glm::radians(coneDegrees));
  std::vector<float> ring[3];
  ForEachTexelNear(map, layout, centre, coneDegrees, [&](int x, int y, const DVec3&, double c, double) {
    if (c >= cosCone) return;
    const Vec3 t = Texel(map, x, y);
    for (int k = 0; k < 3; ++k) ring[k].push_back(t[k]);
  });
  Cone cone;
  for (int k = 0; k < 3; ++k) cone.fill[k] = std::max(0.0f, Median(ring[k]));
  DVec3 weighted(0.0);
  ForEachTexelNear(map, layout, centre, coneDegrees, [&](int x, int y, const DVec3& d, double c, double omega) {
    if (c < cosCone) return;
    weighted += d * std::max(0.0, (Luminance(Texel(map, x, y)) - Luminance(cone.fill)) * omega);
  });
  cone.direction = glm::length(weighted) > 0 ? glm::normalize(weighted) : centre;
  return cone;
}

}  // namespace

Expected<DominantLight> SplitDominantLight(Image& map, LatLongLayout layout, double coneDegrees,
                                           const std::string& name) {
  if (!(coneDegrees > 0 && coneDegrees <= 45))
    return MakeError(name + ": the sun cone must be in (0, 45] degrees, not " + std::to_string(coneDegrees));
  const int w = map.width, h = map.height;
  if (w <= 0 || w != 2 * h || map.channels <= 0 || map.pixels.size() != size_t(w) * h * map.channels)
    return MakeError(name + ": " + std::to_string(w) + "x" + std::to_string(h) +
                     " is not a lat-long map (width must be twice the height)");
  int bx = -1, by = -1;
  double brightest = 0, total = 0;  // total: luminance times solid angle over the map
  for (int y = 0; y < h; ++y) {
    const double omega = LatLongTexelSolidAngle(y, w, h);
    for (int x = 0; x < w; ++x) {
      const Vec3 c = Texel(map, x, y);
      if (!IsFinite(c)) return MakeError(name + ": texel " + std::to_string(x) + "," + std::to_string(y) + " is not finite");
      if (Luminance(c) > brightest) brightest = Luminance(c), bx = x, by = y;
      total += std::max(0.0, Luminance(c)) * omega;
    }
  }
  if (bx < 0) return MakeError(name + ": the map has no light (no texel of positive luminance)");

  // The cone is centred on the excess-weighted direction of the cone about
  // the brightest texel: a sun of several equally bright texels is first
  // found at one of its edges.
  const DVec3 peak = LatLongDirection(bx + 0.5, by + 0.5, w, h, layout);
  const DVec3 centre = MeasureCone(map, layout, peak, coneDegrees).direction;
  DominantLight light;
  light.fill = MeasureCone(map, layout, centre, coneDegrees).fill;
  const double cosCone = std::cos(glm::radians(coneDegrees));
  DVec3 excess(0.0), weighted(0.0);
  std::vector<std::pair<double, DVec3>> cdf;  // running positive excess luminance, texel direction
  ForEachTexelNear(map, layout, centre, coneDegrees, [&](int x, int y, const DVec3& d, double c, double omega) {
    if (c < cosCone) return;
    const DVec3 e = (DVec3(Texel(map, x, y)) - DVec3(light.fill)) * omega;
    excess += e;
    const double positive = std::max(0.0, 0.2126 * e.x + 0.7152 * e.y + 0.0722 * e.z);
    weighted += d * positive;
    if (positive > 0) cdf.push_back({(cdf.empty() ? 0.0 : cdf.back().first) + positive, d});
    float* p = map.At(x, y);
    for (int k = 0; k < std::min(map.channels, 3); ++k) p[k] = light.fill[map.channels >= 3 ? k : 0];
    ++light.texels;
  });
  light.direction = glm::length(weighted) > 0 ? glm::normalize(weighted) : centre;
  light.intensity = Vec3(excess);
  light.share = std::clamp(Luminance(Vec3(excess)) / total, 0.0, 1.0);
  for (int k = 0; k < kSunSamples && !cdf.empty(); ++k) {
    const double u = (k + 0.5) / kSunSamples * cdf.back().first;
    auto it = std::lower_bound(cdf.begin(), cdf.end(), u, [](const auto& a, double v) { return a.first < v; });
    light.samples.push_back(it == cdf.end() ? cdf.back().second : it->second);
  }
  if (light.samples.empty()) light.samples.push_back(light.direction);
  return light;
}

}  // namespace shl
