// Depth of field in the hider: a bucket's samples grouped by the region of
// the lens their lens point lies in (kRegions x kRegions squares over the
// lens square [-1, 1]^2), region-major, then by pixel row, then by pixel:
// the samples of one region in a run of pixels of one row are contiguous,
// so a micropolygon's footprint through one region of the lens is a few
// contiguous runs, one per pixel row, scanned without a branch per pixel.
//
// Each run's samples first meet a cheap conservative test (LensFootprint:
// the micropolygon's box at the sample's own lens point, bounded by lines
// in the lens coordinate); only those that pass go on to the hider's exact
// test, so which samples a micropolygon covers does not change, only how
// many are looked at.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "renderer/reyes/blurlanes.h"
#include "renderer/reyes/bucketing.h"

namespace shl::reyes {

// A micropolygon (still, no motion) as the cheap test sees it. Its corner c
// appears through lens point l at raster p_c + k_c * l on each axis (k_c the
// corner's circle of confusion times the axis' raster scale), which lies
// within [lo + mid * l - half * |l|, hi + mid * l + half * |l|] for lo, hi
// the least and greatest p_c and mid, half the middle and half range of the
// k_c; pad covers the rounding of this bound and of the exact test's.
struct LensFootprint {
  float lo[2], hi[2], mid[2], half[2], pad;
  // p: the corners' raster positions, k: their shifts per unit of lens
  // (both axes, signed as the hider applies them).
  void Set(const double p[4][2], const double k[4][2]);
};

class LensRegions {
 public:
  // Per axis. Fewer regions look at more samples per micropolygon, more
  // make more, shorter runs: 4 x 4 is the fastest on Aqsis' microbe (64
  // samples a pixel) and a 16-sample scene under depth of field, and as
  // fast as 8 x 8 at 256 samples.
  static constexpr int kRegions = 4;

  // Groups the bucket's samples (index pixel * spp + k over the rect's
  // pixels, row-major) by lens region; lensX/lensY in [-1, 1].
  void Build(const Rect& rect, int spp, const std::vector<float>& sx, const std::vector<float>& sy,
             const std::vector<float>& lensX, const std::vector<float>& lensY);

  // The lens square region r of the samples in it (over the whole bucket):
  // false when it holds none.
  bool Bounds(int r, float* lx0, float* lx1, float* ly0, float* ly1) const {
    const Range& b = bounds_[size_t(r)];
    if (b.lx0 > b.lx1) return false;
    *lx0 = b.lx0, *lx1 = b.lx1, *ly0 = b.ly0, *ly1 = b.ly1;
    return true;
  }

  // The lens x range of the samples of lens column rx (the regions rx +
  // kRegions * ry for any ry), the y range of lens row ry: false when empty.
  bool ColumnBounds(int rx, float* l0, float* l1) const { return Span(columns_[size_t(rx)], l0, l1); }
  bool RowBounds(int ry, float* l0, float* l1) const { return Span(rows_[size_t(ry)], l0, l1); }
  bool Empty(int r) const { return bounds_[size_t(r)].lx0 > bounds_[size_t(r)].lx1; }

  // Calls test(sample, x, y, lensX, lensY) for every sample of region r in pixels [px0, px1] x
  // [py0, py1] (raster, inside the rect) that f does not rule out, row by
  // row and in the order of the samples within a pixel.
  template <typename Test>
  void ForCandidates(int r, int px0, int px1, int py0, int py1, const LensFootprint& f, Test&& test) {
    // A row holds a few of the region's samples (about one a pixel): they
    // are looked at four at a time, the lanes past the row's end masked
    // off (the arrays end in kLanes spare entries), so that a row costs one
    // or two passes whose count the branch predictor guesses, and the
    // passes of all rows are gathered before the first test. A branch on
    // a test that passes a fraction of the samples would mispredict: the
    // passes are gathered with arithmetic instead.
    int* candidates = candidates_.data();
    int n = 0;
    const float xLo = f.lo[0] - f.pad, xHi = f.hi[0] + f.pad, yLo = f.lo[1] - f.pad, yHi = f.hi[1] + f.pad;
#ifdef __SSE2__
    // With SSE2 (every x86-64) the four lanes are one vector, and their
    // passes are written at once (blurlanes.h).
    const __m128 vxLo = _mm_set1_ps(xLo), vxHi = _mm_set1_ps(xHi), vyLo = _mm_set1_ps(yLo), vyHi = _mm_set1_ps(yHi);
    const __m128 midX = _mm_set1_ps(f.mid[0]), halfX = _mm_set1_ps(f.half[0]);
    const __m128 midY = _mm_set1_ps(f.mid[1]), halfY = _mm_set1_ps(f.half[1]);
    const __m128 signBit = _mm_set1_ps(-0.0f);
#endif
    for (int py = py0; py <= py1; ++py) {
      const size_t row = (size_t(r) * h_ + size_t(py - y0_)) * w_;
      const int first = start_[row + size_t(px0 - x0_)], last = start_[row + size_t(px1 - x0_) + 1];
      for (int k = first; k < last; k += kLanes) {
#ifdef __SSE2__
        const size_t i = size_t(k);
        const __m128 lx = _mm_loadu_ps(&lx_[i]), ly = _mm_loadu_ps(&ly_[i]), x = _mm_loadu_ps(&x_[i]), y = _mm_loadu_ps(&y_[i]);
        const __m128 mx = _mm_mul_ps(midX, lx), hx = _mm_mul_ps(halfX, _mm_andnot_ps(signBit, lx));
        const __m128 my = _mm_mul_ps(midY, ly), hy = _mm_mul_ps(halfY, _mm_andnot_ps(signBit, ly));
        __m128 in = _mm_and_ps(_mm_cmpge_ps(x, _mm_sub_ps(_mm_add_ps(vxLo, mx), hx)),
                               _mm_cmple_ps(x, _mm_add_ps(_mm_add_ps(vxHi, mx), hx)));
        in = _mm_and_ps(in, _mm_cmpge_ps(y, _mm_sub_ps(_mm_add_ps(vyLo, my), hy)));
        in = _mm_and_ps(in, _mm_cmple_ps(y, _mm_add_ps(_mm_add_ps(vyHi, my), hy)));
        n = AppendLanes(candidates, n, k, _mm_movemask_ps(in) & FirstLanes(last - k));
#else
        for (int j = 0; j < kLanes; ++j) {
          const size_t i = size_t(k + j);
          const float lx = lx_[i], ly = ly_[i], x = x_[i], y = y_[i];
          const float mx = f.mid[0] * lx, hx = f.half[0] * std::abs(lx), my = f.mid[1] * ly, hy = f.half[1] * std::abs(ly);
          candidates[n] = k + j;
          n += (k + j < last) & (x >= xLo + mx - hx) & (x <= xHi + mx + hx) & (y >= yLo + my - hy) & (y <= yHi + my + hy);
        }
#endif
      }
    }
    for (int i = 0; i < n; ++i) {
      const size_t k = size_t(candidates[i]);
      test(order_[k], x_[k], y_[k], lx_[k], ly_[k]);
    }
  }

 private:
  struct Range {
    float lx0, lx1, ly0, ly1;
  };
  int x0_ = 0, y0_ = 0, w_ = 0, h_ = 0;
  std::vector<int> start_;                // (region, row, pixel) -> first sample in order_, and the end
  std::vector<int> order_;                // bucket sample indices, grouped
  std::vector<float> x_, y_, lx_, ly_;    // their positions and lens points, in order_'s order
  std::vector<Range> bounds_;             // per region
  struct Interval {
    float l0 = 1, l1 = -1;
  };
  std::vector<Interval> columns_, rows_;  // per lens column (x) and row (y)
  static bool Span(const Interval& i, float* l0, float* l1) {
    *l0 = i.l0, *l1 = i.l1;
    return i.l0 <= i.l1;
  }
  std::vector<int> candidates_;           // one region's passes
  std::vector<int> key_, fill_;           // Build's counting sort, kept across buckets
  static constexpr int kLanes = kSampleLanes;
};

}  // namespace shl::reyes
