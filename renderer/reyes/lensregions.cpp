#include "renderer/reyes/lensregions.h"

namespace shl::reyes {
namespace {

// A lens coordinate's region (-1..1 onto 0..regions-1).
int RegionOf(float l, int regions) { return std::clamp(int((l + 1) * 0.5f * float(regions)), 0, regions - 1); }

}  // namespace

void LensFootprint::Set(const double p[4][2], const double k[4][2]) {
  double magnitude = 0;
  for (int a = 0; a < 2; ++a) {
    double pLo = p[0][a], pHi = pLo, kLo = k[0][a], kHi = kLo;
    for (int c = 1; c < 4; ++c)
      pLo = std::min(pLo, p[c][a]), pHi = std::max(pHi, p[c][a]), kLo = std::min(kLo, k[c][a]), kHi = std::max(kHi, k[c][a]);
    lo[a] = float(pLo), hi[a] = float(pHi), mid[a] = float(0.5 * (kLo + kHi)), half[a] = float(0.5 * (kHi - kLo));
    magnitude = std::max(magnitude, std::max(std::abs(pLo), std::abs(pHi)) + std::max(std::abs(kLo), std::abs(kHi)));
  }
  // The float bound's few roundings are each within 6e-8 of the magnitude;
  // the exact test rounds the shifted corners to float once more.
  pad = float(1e-3 + 1e-6 * magnitude);
}

void LensRegions::Build(const Rect& rect, int spp, const std::vector<float>& sx, const std::vector<float>& sy,
                        const std::vector<float>& lensX, const std::vector<float>& lensY) {
  x0_ = rect.x0, y0_ = rect.y0, w_ = rect.x1 - rect.x0, h_ = rect.y1 - rect.y0;
  const int regions = kRegions * kRegions;
  const size_t pixels = size_t(w_) * h_, n = pixels * size_t(spp);
  bounds_.assign(size_t(regions), Range{1, -1, 1, -1});
  // Counting sort on (region, pixel): start_ first counts, then the starts.
  start_.assign(size_t(regions) * pixels + 1, 0);
  std::vector<int>& key = key_;
  key.resize(n);
  for (size_t s = 0; s < n; ++s) {
    const int r = RegionOf(lensX[s], kRegions) + kRegions * RegionOf(lensY[s], kRegions);
    key[s] = int(size_t(r) * pixels + s / size_t(spp));
    ++start_[size_t(key[s]) + 1];
    Range& b = bounds_[size_t(r)];
    if (b.lx0 > b.lx1) b = {lensX[s], lensX[s], lensY[s], lensY[s]};
    b.lx0 = std::min(b.lx0, lensX[s]), b.lx1 = std::max(b.lx1, lensX[s]);
    b.ly0 = std::min(b.ly0, lensY[s]), b.ly1 = std::max(b.ly1, lensY[s]);
  }
  columns_.assign(size_t(kRegions), Interval{}), rows_.assign(size_t(kRegions), Interval{});
  const auto widen = [](Interval& i, float l0, float l1) {
    if (i.l0 > i.l1) i = {l0, l1};
    i.l0 = std::min(i.l0, l0), i.l1 = std::max(i.l1, l1);
  };
  for (int r = 0; r < regions; ++r)
    if (const Range& b = bounds_[size_t(r)]; b.lx0 <= b.lx1)
      widen(columns_[size_t(r % kRegions)], b.lx0, b.lx1), widen(rows_[size_t(r / kRegions)], b.ly0, b.ly1);
  for (size_t i = 1; i < start_.size(); ++i) start_[i] += start_[i - 1];
  // (Spare entries past the end for ForCandidates' masked lanes.)
  order_.resize(n), x_.resize(n + kLanes), y_.resize(n + kLanes), lx_.resize(n + kLanes), ly_.resize(n + kLanes);
  std::vector<int>& fill = fill_;
  fill.assign(start_.begin(), start_.end() - 1);
  for (size_t s = 0; s < n; ++s) {  // in sample order within a pixel
    const size_t at = size_t(fill[size_t(key[s])]++);
    order_[at] = int(s), x_[at] = sx[s], y_[at] = sy[s], lx_[at] = lensX[s], ly_[at] = lensY[s];
  }
  candidates_.resize(n + kLanes);
}

}  // namespace shl::reyes
