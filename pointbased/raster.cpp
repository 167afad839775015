#include "pointbased/raster.h"

#include <algorithm>
#include <cmath>

namespace shl::pointbased {

namespace {

// acos within 7e-5 radians (Abramowitz and Stegun 4.4.45): coverage needs
// far less, and libm's acos was a third of the raster's time.
float FastAcos(float x) {
  const float ax = std::min(std::abs(x), 1.0f);
  const float r = std::sqrt(1 - ax) * (1.5707288f + ax * (-0.2121144f + ax * (0.0742610f - 0.0187293f * ax)));
  return x >= 0 ? r : kPiF - r;
}

// Area of the intersection of two circles of radii r1, r2 whose centres are
// d apart (on the sphere's tangent plane: the circles are small next to it).
float CircleOverlap(float r1, float r2, float d) {
  if (d >= r1 + r2) return 0;
  const float small = std::min(r1, r2);
  if (d <= std::abs(r1 - r2)) return kPiF * small * small;
  const float c1 = std::clamp((d * d + r1 * r1 - r2 * r2) / (2 * d * r1), -1.0f, 1.0f);
  const float c2 = std::clamp((d * d + r2 * r2 - r1 * r1) / (2 * d * r2), -1.0f, 1.0f);
  const float k = (-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2);
  return r1 * r1 * FastAcos(c1) + r2 * r2 * FastAcos(c2) - 0.5f * std::sqrt(std::max(0.0f, k));
}

// The part of a blur circle of radius s covered by a circle of radius rho
// whose centre is alpha from the blur circle's (rho <= s / kBlur here):
// CircleOverlap / (pi s^2) as a function of u = rho / s and of where alpha
// lies between the circles' first touch and full containment, tabulated
// once and interpolated (the exact form, two arc cosines and a square root
// per pixel, was most of the raster's time).
class OverlapTable {
 public:
  static constexpr int kU = 64, kE = 64;
  static constexpr float kMaxU = 1.0f / 0.75f + 0.01f;  // s >= kBlur rho
  OverlapTable() {
    for (int i = 0; i <= kU; ++i)
      for (int j = 0; j <= kE; ++j) {
        const float u = kMaxU * float(i) / kU, e = float(j) / kE;
        const float lo = std::abs(u - 1), t = lo + e * 2 * std::min(u, 1.0f);
        table_[i][j] = i == 0 ? 0 : CircleOverlap(u, 1, t) / kPiF;
      }
  }
  float operator()(float rho, float s, float alpha) const {
    const float u = std::min(rho / s, kMaxU), t = alpha / s, lo = std::abs(u - 1);
    if (t >= u + 1) return 0;
    if (t <= lo) return u >= 1 ? 1 : u * u;
    const float x = u / kMaxU * kU, y = (t - lo) / (2 * std::min(u, 1.0f)) * kE;
    const int i = std::min(int(x), kU - 1), j = std::min(int(y), kE - 1);
    const float fx = x - float(i), fy = y - float(j);
    return (1 - fx) * ((1 - fy) * table_[i][j] + fy * table_[i][j + 1]) +
           fx * ((1 - fy) * table_[i + 1][j] + fy * table_[i + 1][j + 1]);
  }

 private:
  float table_[kU + 1][kE + 1];
};

const OverlapTable& Overlap() {
  static const OverlapTable table;
  return table;
}

// Face f looks along +axis (f even) or -axis (f odd); its pixel (i, j) is at
// sign * e_axis + u e_U + v e_V with U = axis + 1, V = axis + 2 (mod 3).
constexpr int Axis(int f) { return f / 2; }
constexpr float Sign(int f) { return f % 2 ? -1.0f : 1.0f; }

// The blur circle's radius as a fraction of the disk's (at least a pixel's).
constexpr float kBlur = 0.75f;
// A pixel this covered counts as full: nothing behind it shows.
constexpr float kFull = 0.9999f;
// Circles of less than this fraction of their pixel's radius go to that pixel alone.
constexpr float kSplat = 0.3f;

// The angle between a cube face's axis and its corners (54.7 degrees): a
// circle further than this plus its radius from the axis misses the face.
const float kFaceCornerAngle = std::acos(1 / std::sqrt(3.0f));
const float kCosCorner = std::cos(kFaceCornerAngle), kSinCorner = std::sin(kFaceCornerAngle);
// The range of a face coordinate (x_U / x_A, the gnomonic projection) over
// the cap of directions within angle reach (sine s) of the unit direction
// d, whose cosine to the face's axis is a > s (the cap stays in front of
// the face) and whose component along that coordinate's axis is du: the
// planes x_U = t x_A through the cap's edge are tangent to it where
// (du - t a)^2 = s^2 (1 + t^2), a quadratic in t.
void CapRange(float a, float du, float s, float& lo, float& hi) {
  const float denom = a * a - s * s;
  const float root = s * std::sqrt(std::max(0.0f, a * a + du * du - s * s));
  lo = (a * du - root) / denom, hi = (a * du + root) / denom;
}

}  // namespace

CubeRaster::CubeRaster(int resolution) : res_(std::clamp(resolution, 2, 256)) {
  const size_t pixels = size_t(6) * size_t(res_) * size_t(res_);
  dir_.resize(pixels), solidAngle_.resize(pixels), sigma_.resize(pixels);
  coverage_.assign(pixels, 0), colour_.assign(pixels, Vec3(0));
  behind_.assign(pixels, 0), layerEnd_.assign(pixels, 0);
  const float step = 2.0f / float(res_);
  size_t p = 0;
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < res_; ++j)
      for (int i = 0; i < res_; ++i, ++p) {
        const float u = -1 + (float(i) + 0.5f) * step, v = -1 + (float(j) + 0.5f) * step;
        Vec3 d(0);
        d[Axis(f)] = Sign(f), d[(Axis(f) + 1) % 3] = u, d[(Axis(f) + 2) % 3] = v;
        const float r2 = 1 + u * u + v * v;
        dir_[p] = d / std::sqrt(r2);
        solidAngle_[p] = step * step / (r2 * std::sqrt(r2));
        sigma_[p] = std::sqrt(solidAngle_[p] / kPiF);
      }
  sigmaMax_ = std::sqrt(step * step / kPiF);
}

void CubeRaster::Clear() {
  std::fill(coverage_.begin(), coverage_.end(), 0.0f);
  std::fill(behind_.begin(), behind_.end(), 0.0f);
  std::fill(layerEnd_.begin(), layerEnd_.end(), 0.0f);
  std::fill(std::begin(fullPixels_), std::end(fullPixels_), 0);
  std::fill(colour_.begin(), colour_.end(), Vec3(0));
}

inline void CubeRaster::AddToPixel(size_t p, float overlap, const Vec3& colour, float depth, float thickness) {
  if (depth > layerEnd_[p]) {  // a new layer starts behind what is there
    behind_[p] = coverage_[p];
    layerEnd_[p] = depth + thickness;
  }
  // The layer's own coverage (coverage - behind, as a fraction of the part
  // the layers in front leave open, 1 - behind) adds up to at most 1, so
  // the pixel's coverage grows by overlap * open up to 1 in all.
  const float add = std::min(overlap * (1 - behind_[p]), 1 - coverage_[p]);
  if (add <= 0) return;
  coverage_[p] = std::min(1.0f, coverage_[p] + add);
  colour_[p] += add * colour;
  if (coverage_[p] >= kFull) {
    coverage_[p] = 1;
    ++fullPixels_[p / (size_t(res_) * size_t(res_))];
  }
}

void CubeRaster::AddDisk(const Vec3& d, float rho, const Vec3& colour, float depth, float thickness) {
  if (!(rho > 0)) return;
  rho = std::min(rho, kPiF / 2);
  // Each pixel takes the part of the circle inside a blur circle around its
  // centre (the pixel's own size, or a fraction of the disk's when that is
  // larger): the covered solid angle is kept, and circles that tile a
  // surface sum to a smooth, nearly even coverage instead of overlapping
  // in some places and leaving gaps in others.
  // A circle much smaller than the pixels it falls between is shared by
  // the four nearest pixels of its face (bilinear weights), each taking its
  // share of the circle's solid angle: the cosine weight hardly changes
  // within a pixel.
  {
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(d[k]) > std::abs(d[axis])) axis = k;
    const float a = std::abs(d[axis]);
    const size_t face = size_t(2 * axis + (d[axis] < 0)) * size_t(res_) * size_t(res_);
    const float x = (d[(axis + 1) % 3] / a + 1) * 0.5f * float(res_) - 0.5f;
    const float y = (d[(axis + 2) % 3] / a + 1) * 0.5f * float(res_) - 0.5f;
    const int i = int(std::floor(x)), j = int(std::floor(y));
    const size_t centre = face + size_t(std::clamp(int(y + 0.5f), 0, res_ - 1)) * size_t(res_) +
                          size_t(std::clamp(int(x + 0.5f), 0, res_ - 1));
    if (a > 0 && rho < kSplat * sigma_[centre]) {
      const float tx = x - float(i), ty = y - float(j);
      const float omega = kPiF * rho * rho;
      for (int dj = 0; dj < 2; ++dj)
        for (int di = 0; di < 2; ++di) {
          const float w = (di ? tx : 1 - tx) * (dj ? ty : 1 - ty);
          const size_t p = face + size_t(std::clamp(j + dj, 0, res_ - 1)) * size_t(res_) +
                           size_t(std::clamp(i + di, 0, res_ - 1));
          if (w > 0) AddToPixel(p, w * omega / solidAngle_[p], colour, depth, thickness);
        }
      return;
    }
  }
  const float blur = kBlur * rho;
  const OverlapTable& overlap = Overlap();
  const float reach = rho + std::max(sigmaMax_, blur);
  const float cosReachAngle = std::cos(std::min(reach, kPiF)), sinReachAngle = std::sin(std::min(reach, kPiF));
  const float cosReach = reach < kPiF ? cosReachAngle : -1.0f;
  const float step = 2.0f / float(res_);
  // Cosines of the angles from a face's axis beyond which the circle misses
  // the face, and within which its bound on the face is small.
  const float cosMiss =
      kFaceCornerAngle + reach < kPiF ? kCosCorner * cosReachAngle - kSinCorner * sinReachAngle : -1.0f;
  for (int f = 0; f < 6; ++f) {
    const float a = d[Axis(f)] * Sign(f);  // cosine to the face's axis
    if (a < cosMiss || fullPixels_[f] == res_ * res_) continue;
    // The pixels whose centres the circle's reach can touch: those within
    // the exact range of its cap on the face in each coordinate (a little
    // wider against rounding); the whole face when the cap reaches behind
    // the face's plane.
    int i0 = 0, i1 = res_ - 1, j0 = 0, j1 = res_ - 1;
    if (reach < kPiF / 2 && a > sinReachAngle) {
      float ulo, uhi, vlo, vhi;
      CapRange(a, d[(Axis(f) + 1) % 3], sinReachAngle, ulo, uhi);
      CapRange(a, d[(Axis(f) + 2) % 3], sinReachAngle, vlo, vhi);
      // Pixel i's centre is at -1 + (i + 0.5) step (clamped first: near the
      // face's plane the range is huge).
      constexpr float kSlack = 1e-3f;
      auto cell = [&](float x) { return (std::clamp(x, -2.0f, 2.0f) + 1) / step - 0.5f; };
      auto first = [&](float x) { return int(std::ceil(cell(x) - kSlack)); };
      auto last = [&](float x) { return int(std::floor(cell(x) + kSlack)); };
      i0 = std::max(0, first(ulo)), i1 = std::min(res_ - 1, last(uhi));
      j0 = std::max(0, first(vlo)), j1 = std::min(res_ - 1, last(vhi));
    }
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const size_t p = (size_t(f) * size_t(res_) + size_t(j)) * size_t(res_) + size_t(i);
        const float cosAlpha = glm::dot(dir_[p], d);
        if (cosAlpha < cosReach || coverage_[p] >= kFull) continue;
        const float alpha = FastAcos(cosAlpha);
        AddToPixel(p, overlap(rho, std::max(sigma_[p], blur), alpha), colour, depth, thickness);
      }
  }
}

CubeRaster::Coverage CubeRaster::Integrate(const Vec3& n, float coneAngle, const Vec3& background) const {
  const float cosCone = std::cos(std::clamp(coneAngle, 0.0f, kPiF / 2));
  double weight = 0, covered = 0;
  DVec3 colour(0);
  for (size_t p = 0; p < dir_.size(); ++p) {
    const float c = glm::dot(n, dir_[p]);
    if (c <= 0 || c < cosCone) continue;
    const double w = double(c) * solidAngle_[p];
    weight += w;
    covered += w * coverage_[p];
    colour += w * (DVec3(colour_[p]) + double(1 - coverage_[p]) * DVec3(background));
  }
  Coverage out;
  if (weight > 0) out.occlusion = float(covered / weight), out.colour = Vec3(colour / weight);
  return out;
}

}  // namespace shl::pointbased
