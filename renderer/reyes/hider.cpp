#include "renderer/reyes/hider.h"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <mutex>
#include <set>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "renderer/reyes/blurdepth.h"
#include "renderer/reyes/blurlanes.h"
#include "renderer/reyes/blurrate.h"
#include "renderer/reyes/bucketing.h"
#include "renderer/reyes/cull.h"
#include "renderer/reyes/displacement.h"
#include "renderer/reyes/display.h"
#include "renderer/reyes/filtertable.h"
#include "renderer/reyes/gridcache.h"
#include "renderer/reyes/lensregions.h"
#include "renderer/reyes/stats.h"
#include "renderer/reyes/motion.h"
#include "renderer/reyes/splittree.h"
#include "util/error.h"
#include "util/parallel.h"
#include "util/random.h"
#include "renderer/reyes/csg.h"  // --- cracks

namespace shl::reyes {
namespace {

// One surface sample behind a sample position: depth, colour and opacity.
struct Fragment {
  float z;
  float c[3], o[3];
  int next;  // the sample's next fragment (-1 ends), in insertion order reversed
  int aov;   // offset of its output variables in the bucket's pool (-1: none)
  bool matte;  // Matte 1: hides what is behind, adds neither colour nor alpha
  const CsgNode* solid;  // --- cracks: the CSG leaf it bounds (csg.h), or null
};

// Seed of the sample pattern of pixel (x, y): the same in every bucket and thread.
uint64_t PixelSeed(int x, int y) {
  return (uint64_t(uint32_t(x)) * 0x9e3779b97f4a7c15ull) ^ (uint64_t(uint32_t(y)) * 0xc2b2ae3d27d4eb4full) ^
         0x5bd1e995ull;
}

// The pixel of raster coordinate v, clamped to [lo, hi] before the int
// conversion: a piece's bound can be huge (or NaN) near the eye plane, and
// converting that to int is undefined.
int ClampedPixel(double v, int lo, int hi) {
  // floor(v) >= lo exactly when v >= lo, and floor(v) <= hi when v < hi + 1
  // (NaN fails the first); in between the truncation, one less below an
  // integer for negative v, is the floor without a call to floor().
  if (!(v >= lo)) return lo;
  if (!(v < double(hi) + 1)) return hi;
  const int i = int(v);
  return double(i) > v ? i - 1 : i;
}

// --- perf22: std::nextafter(float(i), float(i - 1)), the last float before
// pixel edge i, without the libm call for positive edges (once per pixel of
// every bucket): the float one below in bits.
float FloatBefore(int i) {
  const float edge = float(i), previous = float(i - 1);
  if (!(edge > 0 && previous < edge)) return std::nextafter(edge, previous);
  return std::bit_cast<float>(std::bit_cast<uint32_t>(edge) - 1);
}

struct RasterPoint {
  float x, y;
  bool operator<(const RasterPoint& o) const { return x < o.x || (x == o.x && y < o.y); }
};

// Edge function of (x, y) against the line p -> q, computed from the
// lesser endpoint so that the two triangles sharing an edge get the same
// value (negated by *flip when p, q come in the other order).
float EdgeValue(RasterPoint p, RasterPoint q, float x, float y, bool* flip) {
  *flip = q < p;
  if (*flip) std::swap(p, q);
  return (q.x - p.x) * (y - p.y) - (q.y - p.y) * (x - p.x);
}

// Whether samples are in triangle (a, b, c), with their barycentric
// weights. Samples on an edge belong to the triangle whose inside lies to
// the edge's +x side (or +y for horizontal edges): a top-left rule, so a
// sample on an edge shared by two micropolygons is counted once.
// What does not depend on the sample (each edge's lesser endpoint, its
// value at the opposite corner, the rule's verdict for samples on it) is
// set up once per triangle, not once per sample; a sample's edge values
// are then the same arithmetic as EdgeValue's, so the same bits.
struct MicroTriangle {
  RasterPoint lo[3];
  float dx[3], dy[3], er[3];
  bool onEdgeInside[3];
  bool degenerate = false;

  MicroTriangle() = default;  // set before use (SampleGrid sets a micropolygon's up at its first sample)
  MicroTriangle(RasterPoint a, RasterPoint b, RasterPoint c) {
    const RasterPoint tri[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      RasterPoint p = tri[(k + 1) % 3], q = tri[(k + 2) % 3];
      const RasterPoint r = tri[k];
      bool flip;
      er[k] = EdgeValue(p, q, r.x, r.y, &flip);
      if (er[k] == 0) degenerate = true;
      if (flip) std::swap(p, q);
      lo[k] = p, dx[k] = q.x - p.x, dy[k] = q.y - p.y;
      // The edge's normal towards r: (-(dy), dx) of the lesser-first edge, times er's sign.
      const float nx = -dy[k] * (er[k] > 0 ? 1 : -1), ny = dx[k] * (er[k] > 0 ? 1 : -1);
      onEdgeInside[k] = nx > 0 || (nx == 0 && ny > 0);
    }
  }

  bool Weights(float x, float y, float* la, float* lb, float* lc) const {
    if (degenerate) return false;
    float e[3];
    for (int k = 0; k < 3; ++k) {
      e[k] = dx[k] * (y - lo[k].y) - dy[k] * (x - lo[k].x);
      if (e[k] == 0 ? !onEdgeInside[k] : (e[k] > 0) != (er[k] > 0)) return false;
    }
    *la = e[0] / er[0], *lb = e[1] / er[1], *lc = e[2] / er[2];
    return true;
  }

#if defined(__SSE2__)
  // --- perf22: Weights' verdict for four samples at once (bit k: sample k
  // is inside), lane by lane the same arithmetic and comparisons, so the
  // same verdicts; the weights of the samples inside are Weights' own.
  int Inside4(__m128 x, __m128 y) const {
    if (degenerate) return 0;
    const __m128 zero = _mm_setzero_ps();
    __m128 inside = _mm_castsi128_ps(_mm_set1_epi32(-1));
    for (int k = 0; k < 3; ++k) {
      const __m128 e = _mm_sub_ps(_mm_mul_ps(_mm_set1_ps(dx[k]), _mm_sub_ps(y, _mm_set1_ps(lo[k].y))),
                                  _mm_mul_ps(_mm_set1_ps(dy[k]), _mm_sub_ps(x, _mm_set1_ps(lo[k].x))));
      // e == 0 ? onEdgeInside : (e > 0) == (er > 0)
      const __m128 onEdge = _mm_cmpeq_ps(e, zero), positive = _mm_cmpgt_ps(e, zero);
      const __m128 sameSide = er[k] > 0 ? positive : _mm_andnot_ps(positive, _mm_castsi128_ps(_mm_set1_epi32(-1)));
      const __m128 edgeRule = onEdgeInside[k] ? onEdge : zero;
      inside = _mm_and_ps(inside, _mm_or_ps(edgeRule, _mm_andnot_ps(onEdge, sameSide)));
    }
    return _mm_movemask_ps(inside);
  }
#endif
};

// MicroTriangle(a, b, c).Weights(x, y, ...) for a triangle that meets one
// sample only (the blurred hider's, whose corners move with each sample's
// time and lens point): edge by edge with the same arithmetic, giving up at
// the first edge that rules the sample out rather than setting up all three
// (most samples in a micropolygon's box miss one of its triangles).
bool FillWeights(RasterPoint a, RasterPoint b, RasterPoint c, float x, float y, float* la, float* lb, float* lc) {
  const RasterPoint tri[3] = {a, b, c};
  float e[3], er[3];
  for (int k = 0; k < 3; ++k) {
    RasterPoint p = tri[(k + 1) % 3], q = tri[(k + 2) % 3];
    bool flip;
    er[k] = EdgeValue(p, q, tri[k].x, tri[k].y, &flip);
    if (er[k] == 0) return false;  // degenerate
    if (flip) std::swap(p, q);
    const float dx = q.x - p.x, dy = q.y - p.y;
    e[k] = dx * (y - p.y) - dy * (x - p.x);
    const float nx = -dy * (er[k] > 0 ? 1 : -1), ny = dx * (er[k] > 0 ? 1 : -1);
    const bool onEdgeInside = nx > 0 || (nx == 0 && ny > 0);
    if (e[k] == 0 ? !onEdgeInside : (e[k] > 0) != (er[k] > 0)) return false;
  }
  *la = e[0] / er[0], *lb = e[1] / er[1], *lc = e[2] / er[2];
  return true;
}

// Grid::rasterX/Y and rowBox of a static grid (the hider's projection).
void SetRasterPositions(const Camera& cam, Grid& g) {
  const size_t n = size_t(g.Size());
  g.rasterX.resize(n), g.rasterY.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const DVec3 q = cam.ToRaster(DVec3(g.P[i * 3], g.P[i * 3 + 1], g.P[i * 3 + 2]));
    g.rasterX[i] = float(q.x), g.rasterY[i] = float(q.y);
  }
  g.rowBox.assign(size_t(std::max(g.nv - 1, 0)) * 4, 0.f);
  for (int j = 0; j + 1 < g.nv; ++j) {
    float box[4] = {FLT_MAX, -FLT_MAX, FLT_MAX, -FLT_MAX};
    bool nan = false;
    for (size_t i = size_t(j) * g.nu; i < size_t(j + 2) * g.nu; ++i) {
      const float x = g.rasterX[i], y = g.rasterY[i];
      nan = nan || std::isnan(x) || std::isnan(y);
      box[0] = std::min(box[0], x), box[1] = std::max(box[1], x);
      box[2] = std::min(box[2], y), box[3] = std::max(box[3], y);
    }
    // A NaN corner makes a micropolygon's own box test what it may: the
    // row's box then rejects nothing.
    if (nan) box[0] = box[2] = -INFINITY, box[1] = box[3] = INFINITY;
    std::copy(box, box + 4, &g.rowBox[size_t(j) * 4]);
  }
}

void ReportShadingError(const std::string& message) {
  static std::mutex mutex;
  static std::set<std::string> seen;
  std::lock_guard<std::mutex> lock(mutex);
  if (seen.insert(message).second) Report(Severity::Error, {}, message + " (grids of this shader are skipped)");
}

class BucketRenderer {
 public:
  BucketRenderer(const Options& o, const Camera& cam, const FrameShading& shading, const BucketLayout& layout,
                 const SplitTree& tree, const std::vector<std::shared_ptr<SplitNode>>& roots, GridCache& cache,
                 RenderStats& stats)
      : o_(o), cam_(cam), shading_(shading), layout_(layout), tree_(tree), roots_(roots), cache_(cache),
        stats_(stats), spp_(o.xSamples * o.ySamples), dofScale_(DofScale(o, cam)) {}

  // Bucket number `bucket` of the layout, from the frame primitives that reach it.
  void Render(int bucket, const std::vector<const Primitive*>& prims, FrameImage& img);

 private:
  void SetupSamples();
  void Process(const std::shared_ptr<SplitNode>& root);
  void DiceAndSample(const SplitNode& node);
  // --- dicerate: this bucket stops node's tree (the limit on pieces): what
  // the tree holds for the bucket is counted as visited, so it is freed
  // after its last bucket all the same.
  void Drop(const std::shared_ptr<SplitNode>& node);
  void SampleGrid(const Grid& g);
  void Insert(int sample, float z, const float* c, const float* op, const float* aov);
  void Resolve();
  void Filter(FrameImage& img);
  void FilterWith(const PixelFilter& f, std::vector<float>& rgba, std::vector<float>& aov, const FrameImage& img);
  // --- hider: clipping planes, the two nearest surfaces, output variables, depth filters
  bool Clipped(float x, float y, float z) const;
  bool Occluded(const Box& b, const double r[4], bool* unseen) const;
  void SetupTimeAndLens(SplitMix64& rng, size_t base);
  void SampleBlurredGrid(const Grid& g);
  void FlatShade(const Grid& g, const int v[4], float* c, float* o);
  void InsertSample(const Grid& g, int s, float z, const int idx[3], const float l[3], const float* flatC,
                    const float* flatO);
  void TrackSurfaces(int sample, float z);
  void ResolveAov(int sample);
  float PixelDepth(int base) const;

  const Options& o_;
  const Camera& cam_;
  const FrameShading& shading_;
  const BucketLayout& layout_;
  const SplitTree& tree_;
  const std::vector<std::shared_ptr<SplitNode>>& roots_;  // by frameIndex
  int bucket_ = 0;
  GridCache& cache_;
  RenderStats& stats_;
  int spp_;
  Rect own_{}, rect_{};
  int w_ = 0, h_ = 0;  // of the sample rectangle, in pixels
  std::vector<float> sx_, sy_;            // sample positions (raster)
  std::vector<float> opaqueZ_;            // nearest opaque fragment per sample
  std::vector<int> head_;                 // fragment list per sample
  std::vector<Fragment> frags_;
  std::vector<float> color_, alpha_, depth_;  // resolved samples (3, 1, 1 per sample)
  std::vector<int> scratch_;
  // --- hider
  int aovComps_ = 0;
  std::vector<float> aovPool_;       // aovComps_ per fragment
  std::vector<float> aovResolved_;   // aovComps_ per sample
  std::vector<float> aovTmp_, aovFlat_;
  std::vector<float> z1_, z2_;       // the two nearest surfaces per sample (midpoint)
  bool matte_ = false;                 // the grid being sampled is a Matte object
  bool blurred_ = false;               // samples have times and lens positions
  double dofScale_ = 0;                // DofScale()
  std::vector<float> time_, lensX_, lensY_;
  // Depth of field: the samples grouped by the lens region their lens
  // position falls in (lensregions.h).
  LensRegions lens_;
  void OrderSamplesByLensRegion();
  std::vector<DVec3> keyP_;            // a micropolygon's corners at each time
  // --- mblur: motion blur, each pixel's samples ordered by time stratum
  // (kTimeStrata strata over the shutter; stratum k holds the times in
  // [stratumEdge_[k], stratumEdge_[k + 1]), the last also its end),
  // timeStart_[k * pixels + pixel] the first of stratum k in timeOrder_
  // (stratum-major, so that a row of pixels reads adjacent starts; k =
  // kTimeStrata: the pixel's end).
  // Empty when the shutter does not open.
  static constexpr int kTimeStrata = 64;
  std::vector<int> timeOrder_, timeStart_;
  std::vector<float> timeX_, timeY_, timeT_;  // the samples' positions and times in timeOrder_'s order
  std::vector<float> stratumEdge_;
  void OrderSamplesByTimeStratum();
  // The stratum of time t: how many inner edges lie at or before it.
  int StratumOf(double t) const;
  // A grid point projected at the end of a shutter interval.
  struct EdgePoint {
    double x, y, z;  // raster position and camera depth
    double shift;    // the lens shift (circle of confusion, signed)
    bool behindEye;
  };
  std::vector<EdgePoint> edgePoints_;  // (intervals + 1) rows of the grid's points
  // What one shutter interval's bound costs a micropolygon, in pixel visits
  // (measured on Aqsis' features/motionblur/camera.rib and deformation.rib
  // and a sphere rushing at the camera under depth of field: since a
  // pixel's samples are gathered four a lane, 150 is best on the first two,
  // 15 to 400 the same on the third).
  static constexpr double kIntervalCost = 150;
  // --- mblur2: what QuickReject's lines in time are grown by (pixels): far
  // beyond the rounding of the bounds they stand for.
  static constexpr double kLinePad = 1e-3;
  std::vector<int> candidates_;  // a pixel's samples that pass the box tests
  // --- quadric: the filters' weight tables (filtertable.h), made on a
  // filter's first bucket and kept for the frame's others.
  std::vector<std::pair<const PixelFilter*, FilterTable>> filterTables_;
  const FilterTable& TableOf(const PixelFilter& f);
  // --- perf21: FilterWith's sums per own pixel, and a sample's x factors
  // towards the columns its filter reaches.
  std::vector<double> filterSum_;
  // Whether the image's filters (the frame's and its layers') have no negative weight.
  bool BlankFiltersToZero(const FrameImage& img) {
    if (!TableOf(o_.filter).NonNegative()) return false;
    for (const FrameImage::Layer& layer : img.layers)
      if (!TableOf(layer.filter).NonNegative()) return false;
    return true;
  }
  std::vector<FilterTable::Factor> factorX_;
  std::vector<int> columnX_;
  // --- cracks: CSG (csg.h): the solid leaf of the grid being sampled,
  // whether the bucket holds solid fragments, scratch for Resolve.
  const CsgNode* solid_ = nullptr;
  bool solidFrags_ = false;
  std::vector<const CsgNode*> csgInside_;
  // --- perf22: SampleGrid's samples of a pixel inside a micropolygon's box.
  std::vector<int> inBox_;
  // --- perf22: the part of the sample rectangle (raster x0, x1, y0, y1)
  // holding every sample that some own pixel's filter weighs: a sample of
  // the margin beyond it (about half of the margin's under the default
  // gaussian) cannot change the image, and the static hider neither samples
  // it nor waits for it to be covered when culling. Everything when the
  // filters' reach is not known exactly or samples blur.
  float live_[4] = {-INFINITY, INFINITY, -INFINITY, INFINITY};
  void SetLiveRegion(const FrameImage& img);
  bool Live(float x, float y) const { return x >= live_[0] && x <= live_[1] && y >= live_[2] && y <= live_[3]; }
};

// Motion blur and depth of field: each sample of a pixel gets a time in the
// shutter interval and a point on the lens, both stratified over the
// pixel's samples in an order shuffled by the pixel's generator (so that
// time and lens do not follow the sample's position).
void BucketRenderer::SetupTimeAndLens(SplitMix64& rng, size_t base) {
  std::vector<int>& order = scratch_;
  auto shuffle = [&]() {
    order.resize(size_t(spp_));
    for (int k = 0; k < spp_; ++k) order[size_t(k)] = k;
    for (int k = spp_ - 1; k > 0; --k) std::swap(order[size_t(k)], order[size_t(rng.Next() % uint64_t(k + 1))]);
  };
  shuffle();
  for (int k = 0; k < spp_; ++k) {
    const float u = (order[size_t(k)] + 0.5f + o_.jitter * (rng.UniformFloat() - 0.5f)) / spp_;
    time_[base + size_t(k)] = o_.shutter[0] + (o_.shutter[1] - o_.shutter[0]) * u;
  }
  shuffle();
  for (int k = 0; k < spp_; ++k) {
    const int a = order[size_t(k)] % o_.xSamples, b = order[size_t(k)] / o_.xSamples;
    const float u = (a + 0.5f + o_.jitter * (rng.UniformFloat() - 0.5f)) / o_.xSamples;
    const float v = (b + 0.5f + o_.jitter * (rng.UniformFloat() - 0.5f)) / o_.ySamples;
    // Without depth of field the lens points stay 0 (SetupSamples): the
    // generator is still drawn from, so that the pattern is the same.
    if (dofScale_ == 0) continue;
    // Shirley's concentric map of the square onto the unit disk.
    const float px = 2 * u - 1, py = 2 * v - 1;
    float r = 0, phi = 0;
    if (px == 0 && py == 0) r = 0;
    else if (std::abs(px) > std::abs(py)) r = px, phi = float(kPi / 4) * (py / px);
    else r = py, phi = float(kPi / 2) - float(kPi / 4) * (px / py);
    lensX_[base + size_t(k)] = r * std::cos(phi), lensY_[base + size_t(k)] = r * std::sin(phi);
  }
}

void BucketRenderer::SetupSamples() {
  const size_t n = size_t(w_) * h_ * spp_;
  sx_.resize(n), sy_.resize(n);
  blurred_ = o_.shutter[1] > o_.shutter[0] || dofScale_ > 0;
  if (blurred_) time_.assign(n, o_.shutter[0]), lensX_.assign(n, 0.f), lensY_.assign(n, 0.f);
  for (int y = rect_.y0; y < rect_.y1; ++y) {
    const float lastY = FloatBefore(y + 1);
    for (int x = rect_.x0; x < rect_.x1; ++x) {
      SplitMix64 rng{PixelSeed(x, y)};
      const size_t base = (size_t(y - rect_.y0) * w_ + (x - rect_.x0)) * spp_;
      const float lastX = FloatBefore(x + 1);
      // Sample k = b * xSamples + a is stratum (a, b), in k's order (the generator's).
      for (int b = 0, k = 0; b < o_.ySamples; ++b)
        for (int a = 0; a < o_.xSamples; ++a, ++k) {
          const float jx = rng.UniformFloat(), jy = rng.UniformFloat();
          // Rounded up, a jitter just below 1 puts a sample on its pixel's
          // far edge, where only the micropolygons of the next pixel look
          // for it (they test the samples of the pixels their bound
          // overlaps): a sample lost (a pinhole in thesis listing 2.1's
          // sphere). Samples stay inside their pixel.
          sx_[base + k] = std::min(float(x) + (a + 0.5f + o_.jitter * (jx - 0.5f)) / o_.xSamples, lastX);
          sy_[base + k] = std::min(float(y) + (b + 0.5f + o_.jitter * (jy - 0.5f)) / o_.ySamples, lastY);
        }
      if (blurred_) SetupTimeAndLens(rng, base);
    }
  }
  if (blurred_ && dofScale_ > 0) OrderSamplesByLensRegion();
  if (blurred_ && o_.shutter[1] > o_.shutter[0]) OrderSamplesByTimeStratum();
  else timeStart_.clear();
  opaqueZ_.assign(n, FLT_MAX);
  head_.assign(n, -1);
  frags_.clear();
  solidFrags_ = false;  // --- cracks
  aovComps_ = shading_.aovs.comps;
  aovPool_.clear();
  aovTmp_.assign(size_t(aovComps_), 0.f), aovFlat_.assign(size_t(aovComps_), 0.f);
  if (o_.depthFilter == DepthFilter::Midpoint) z1_.assign(n, FLT_MAX), z2_.assign(n, FLT_MAX);
}

// A separable filter's weight is 0 beyond its half widths (FilterTable
// tests its support exactly): a sample farther than them from every own
// pixel centre (with a pad far beyond the rounding of the offsets) is
// weighed by none.
void BucketRenderer::SetLiveRegion(const FrameImage& img) {
  live_[0] = live_[2] = -INFINITY, live_[1] = live_[3] = INFINITY;
  if (blurred_) return;
  float hx = 0, hy = 0;
  const auto reach = [&](const PixelFilter& f) {
    if (!TableOf(f).Separable()) return false;
    hx = std::max(hx, f.xWidth * 0.5f), hy = std::max(hy, f.yWidth * 0.5f);
    return true;
  };
  if (!reach(o_.filter)) return;
  for (const FrameImage::Layer& layer : img.layers)
    if (!reach(layer.filter)) return;
  // A pixel's own samples are live under any filter: its depth (rgbz, the
  // depth filters) is taken from all of them, unfiltered.
  hx = std::max(hx, 0.5f), hy = std::max(hy, 0.5f);
  // In double, grown with the coordinates (far beyond float's rounding of
  // raster positions in images of millions of pixels).
  const auto pad = [](int a, int b) { return 0.01 + 1e-6 * (std::abs(double(a)) + std::abs(double(b))); };
  const double px = pad(own_.x0, own_.x1), py = pad(own_.y0, own_.y1);
  live_[0] = float(own_.x0 + 0.5 - hx - px), live_[1] = float(own_.x1 - 0.5 + hx + px);
  live_[2] = float(own_.y0 + 0.5 - hy - py), live_[3] = float(own_.y1 - 0.5 + hy + py);
}

void BucketRenderer::OrderSamplesByLensRegion() { lens_.Build(rect_, spp_, sx_, sy_, lensX_, lensY_); }

// The strata's edges: equal parts of the shutter, the outer two moved out
// to the bucket's earliest and latest sample times should rounding put a
// time beyond the shutter.
void BucketRenderer::OrderSamplesByTimeStratum() {
  const int pixels = w_ * h_;
  const float open = o_.shutter[0], close = o_.shutter[1];
  stratumEdge_.resize(kTimeStrata + 1);
  for (int k = 0; k <= kTimeStrata; ++k) stratumEdge_[size_t(k)] = open + (close - open) * k / kTimeStrata;
  // (In locals: through the vector's elements every step would store, as
  // they might alias time_'s.)
  float first = stratumEdge_[0], last = stratumEdge_.back();
  for (float t : time_) first = std::min(first, t), last = std::max(last, t);
  stratumEdge_[0] = first, stratumEdge_.back() = last;
  const auto stratumOf = [&](size_t s) { return StratumOf(time_[s]); };
  timeOrder_.resize(size_t(pixels) * spp_);
  timeStart_.assign(size_t(pixels) * (kTimeStrata + 1), 0);
  std::vector<int>& stratum = scratch_;
  stratum.resize(size_t(spp_));
  for (int p = 0; p < pixels; ++p) {
    int count[kTimeStrata] = {}, fill[kTimeStrata];
    for (int k = 0; k < spp_; ++k) ++count[stratum[size_t(k)] = stratumOf(size_t(p) * spp_ + k)];
    int at = p * spp_;
    for (int r = 0; r < kTimeStrata; ++r) timeStart_[size_t(r) * pixels + p] = fill[r] = at, at += count[r];
    timeStart_[size_t(kTimeStrata) * pixels + p] = at;
    for (int k = 0; k < spp_; ++k) timeOrder_[size_t(fill[stratum[size_t(k)]]++)] = p * spp_ + k;
  }
  // (Spare entries past the end for SampleBlurredGrid's masked lanes.)
  const size_t spare = timeOrder_.size() + kSampleLanes;
  timeX_.resize(spare), timeY_.resize(spare), timeT_.resize(spare);
  for (size_t k = 0; k < timeOrder_.size(); ++k) {
    const size_t s = size_t(timeOrder_[k]);
    timeX_[k] = sx_[s], timeY_[k] = sy_[s], timeT_[k] = time_[s];
  }
}

// The estimate from the time's fraction of the shutter, settled against
// the edges themselves, which round either way of it.
int BucketRenderer::StratumOf(double t) const {
  const double open = o_.shutter[0], close = o_.shutter[1];
  int k = std::clamp(int((t - open) * (kTimeStrata / (close - open))), 0, kTimeStrata - 1);
  while (k > 0 && t < stratumEdge_[size_t(k)]) --k;
  while (k + 1 < kTimeStrata && t >= stratumEdge_[size_t(k) + 1]) ++k;
  return k;
}

void BucketRenderer::Render(int bucket, const std::vector<const Primitive*>& prims, FrameImage& img) {
  bucket_ = bucket;
  own_ = layout_.own[size_t(bucket)], rect_ = layout_.samples[size_t(bucket)];
  w_ = rect_.x1 - rect_.x0, h_ = rect_.y1 - rect_.y0;
  // --- perf21: a bucket where nothing is drawn, under filters without
  // negative weights, filters to +0 colour, alpha and output variables and
  // FLT_MAX depth: what the frame's image starts as. Such a bucket (about
  // half of listing 2.1's, around the sphere) is left as it is: without
  // primitives its samples are not even placed.
  const bool blankIsInitial = o_.hiderNull || BlankFiltersToZero(img);
  if (prims.empty() && blankIsInitial) {
    stats_.samples += int64_t(w_) * h_ * spp_;
    return;
  }
  SetupSamples();
  SetLiveRegion(img);
  stats_.samples += int64_t(sx_.size());
  {
    PhaseTimer timer(stats_.processNs);
    for (const Primitive* p : prims) Process(roots_[size_t(p->frameIndex)]);
  }
  if (o_.hiderNull) return;  // shaded for the shaders' side effects only
  stats_.fragments += int64_t(frags_.size());
  if (frags_.empty() && z1_.empty() && blankIsInitial) return;
  PhaseTimer timer(stats_.filterNs);
  Resolve();
  Filter(img);
}

// Pieces one primitive may split into in one bucket (a sphere at 512x512
// takes about 50 per bucket; a bucket holds at most a few thousand grids).
constexpr int64_t kMaxPiecesPerBucket = int64_t(1) << 16;

void BucketRenderer::Process(const std::shared_ptr<SplitNode>& rootNode) {
  // Depth-first over the frame's split tree (splittree.h), through the
  // nodes this bucket keeps; the first bucket to reach a node decides it.
  // An aggregate's (a mesh's) pieces that are not aggregates themselves
  // start a split tree of their own: the piece limit counts per such tree.
  std::vector<std::shared_ptr<SplitNode>> stack;
  int64_t pieces = 0;   // taken off the stack so far (since the current tree's root)
  size_t treeBase = 0;  // the stack below the current tree's pieces
  std::shared_ptr<SplitNode> node = rootNode;
  for (;;) {
    SplitNode& n = *node;
    tree_.Expand(n);
    if (n.KeptIn(bucket_)) {
      if (n.kind == SplitNode::Kind::Split) stack.insert(stack.end(), n.children.begin(), n.children.end());
      else if (n.kind == SplitNode::Kind::Dice) DiceAndSample(n);
    }
    SplitTree::Visited(n);
    if (stack.empty()) break;
    if (pieces > kMaxPiecesPerBucket) {
      // Pieces that cannot fix a dicing rate can split without end (a
      // triangle spanning 1e38 units split down to slivers one ulp wide,
      // both halves still in the bucket): stop this tree, and say so once
      // per frame.
      ++stats_.splitDrops;
      for (size_t k = treeBase; k < stack.size(); ++k) Drop(stack[k]);
      stack.resize(treeBase);
      pieces = 0;
    }
    if (stack.empty()) break;
    const SplitNode& top = *stack.back();
    if (top.subRoot) pieces = 0, treeBase = stack.size() - 1;
    else if (!top.prim->Aggregate()) ++pieces;
    node = std::move(stack.back());
    stack.pop_back();
  }
}

void BucketRenderer::Drop(const std::shared_ptr<SplitNode>& node) {
  SplitNode& n = *node;
  if (!SplitTree::Drop(n, bucket_)) {
    tree_.Expand(n);  // decided, or being decided by another bucket: wait for it
    if (n.KeptIn(bucket_)) {
      // The pieces below were made with a visit of this bucket to come.
      if (n.kind == SplitNode::Kind::Split)
        for (const auto& child : n.children) Drop(child);
      else if (n.kind == SplitNode::Kind::Dice)
        cache_.Release(GridCache::Key{n.root, n.path}, n.path ? n.Users() : 1);
    }
  }
  SplitTree::Visited(n);
}

// A node to dice in this bucket: its grid made (diced and shaded) by the
// first bucket that needs it and shared with the others that keep it,
// unless opaque samples here hide it already.
void BucketRenderer::DiceAndSample(const SplitNode& n) {
  const Primitive& p = *n.prim;
  const int nu = n.nu, nv = n.nv;
  auto make = [&]() -> std::shared_ptr<const Grid> {
    auto grid = std::make_shared<Grid>();
    {
      PhaseTimer timer(stats_.diceNs);
      p.Dice(nu + 1, nv + 1, cam_, *grid);
      DiceMotion(p, nu + 1, nv + 1, *grid);
    }
    const DVec3 pad = DisplacementPad(*p.attributes, p.cameraFromObject);
    for (int k = 0; k < 3; ++k) grid->displacementPad[k] = float(pad[k]);
    grid->randomSeed = SplitMix64{SplitMix64{uint64_t(n.root->frameIndex)}.Next() ^ n.path}.Next();
    ++stats_.grids;
    stats_.micropolygons += int64_t(nu) * nv;
    const std::vector<float> dicedP = p.motion ? grid->P : std::vector<float>();
    PhaseTimer timer(stats_.shadeNs);
    Status s = ShadeGrid(*grid, shading_);
    MoveMotionWithShading(dicedP, *grid);
    p.Stitch(*grid);
    if (grid->motionTimes.empty() && dofScale_ == 0 && !o_.hiderNull) SetRasterPositions(cam_, *grid);
    if (s.ok()) return grid;
    ++stats_.shadingErrors;
    ReportShadingError(s.message());
    return nullptr;
  };
  const int users = n.path ? n.Users() : 1;
  const GridCache::Key key{n.root, n.path};
  bool unseen = false;
  if (p.attributes->cullHidden && Occluded(n.bound, n.raster, &unseen)) {
    if (!unseen) ++stats_.occluded;
    cache_.Release(key, users);
  } else if (auto grid = cache_.Get(key, users, make); grid && !o_.hiderNull) {
    PhaseTimer timer(stats_.sampleNs);
    SampleGrid(*grid);
  }
}

void BucketRenderer::Insert(int sample, float z, const float* c, const float* op, const float* aov) {
  if (z < cam_.hither || z > cam_.yon) return;
  // (A solid's surfaces count for the midpoint depth filter only where CSG
  // keeps them: in Resolve.)
  if (!z1_.empty() && !solid_) TrackSurfaces(sample, z);
  if (z >= opaqueZ_[size_t(sample)]) return;
  Fragment f;
  f.z = z;
  for (int k = 0; k < 3; ++k) f.c[k] = c[k], f.o[k] = op[k];
  f.aov = -1;
  if (aovComps_ > 0) {
    f.aov = int(aovPool_.size());
    aovPool_.insert(aovPool_.end(), aov, aov + aovComps_);
  }
  f.next = head_[size_t(sample)];
  f.matte = matte_;
  // --- cracks: a solid's surface hides nothing before CSG has resolved it.
  f.solid = solid_;
  solidFrags_ = solidFrags_ || solid_;
  head_[size_t(sample)] = int(frags_.size());
  frags_.push_back(f);
  if (op[0] >= 1 && op[1] >= 1 && op[2] >= 1 && !solid_) opaqueZ_[size_t(sample)] = z;
}

void BucketRenderer::SampleGrid(const Grid& g) {
  matte_ = g.attributes->matte;
  solid_ = g.attributes->solid.get();  // --- cracks: solids are sampled on both sides
  if (!g.motionTimes.empty() || dofScale_ > 0) return SampleBlurredGrid(g);
  // A static grid has its raster positions and row boxes from its making
  // (SetRasterPositions, under the same condition as this path).
  DCHECK(g.rasterX.size() == size_t(g.Size()) && g.rowBox.size() == size_t(std::max(g.nv - 1, 0)) * 4);
  const float *rx = g.rasterX.data(), *ry = g.rasterY.data();
  const bool oneSided = g.attributes->OneSided();
  const bool smooth = g.attributes->smoothShading;
  auto Pt = [&](int i) { return RasterPoint{rx[size_t(i)], ry[size_t(i)]}; };
  // --- perf22: the sample positions through locals (Insert's stores could
  // alias the members' data pointers for the compiler).
  const float *const sxs = sx_.data(), *const sys = sy_.data();
  inBox_.resize(size_t(spp_));
  int* const inBox = inBox_.data();
  for (int j = 0; j + 1 < g.nv; ++j) {
    // A row whose box misses the bucket holds no micropolygon that reaches it.
    if (const float* b = &g.rowBox[size_t(j) * 4];
        !(b[1] >= rect_.x0 && b[0] < rect_.x1 && b[3] >= rect_.y0 && b[2] < rect_.y1 && b[1] >= live_[0] &&
               b[0] <= live_[1] && b[3] >= live_[2] && b[2] <= live_[3]))
      continue;
    for (int i = 0; i + 1 < g.nu; ++i) {
      // Corners counter-clockwise in (u, v): a (i,j), b (i+1,j), c (i+1,j+1), d (i,j+1).
      const int v[4] = {j * g.nu + i, j * g.nu + i + 1, (j + 1) * g.nu + i + 1, (j + 1) * g.nu + i};
      if (oneSided && FacesAway(g, v[0]) && FacesAway(g, v[1]) && FacesAway(g, v[2]) && FacesAway(g, v[3])) continue;
      float minX = rx[size_t(v[0])], maxX = minX, minY = ry[size_t(v[0])], maxY = minY;
      for (int k = 1; k < 4; ++k) {
        minX = std::min(minX, rx[size_t(v[k])]), maxX = std::max(maxX, rx[size_t(v[k])]);
        minY = std::min(minY, ry[size_t(v[k])]), maxY = std::max(maxY, ry[size_t(v[k])]);
      }
      if (!(maxX >= rect_.x0 && minX < rect_.x1 && maxY >= rect_.y0 && minY < rect_.y1)) continue;
      // --- perf22: of the samples in the box only the live ones matter (SetLiveRegion).
      const float boxX0 = std::max(minX, live_[0]), boxX1 = std::min(maxX, live_[1]);
      const float boxY0 = std::max(minY, live_[2]), boxY1 = std::min(maxY, live_[3]);
      if (!(boxX0 <= boxX1 && boxY0 <= boxY1)) continue;
      const int px0 = ClampedPixel(boxX0, rect_.x0, rect_.x1), px1 = ClampedPixel(boxX1, rect_.x0 - 1, rect_.x1 - 1);
      const int py0 = ClampedPixel(boxY0, rect_.y0, rect_.y1), py1 = ClampedPixel(boxY1, rect_.y0 - 1, rect_.y1 - 1);
      float flatC[3] = {0, 0, 0}, flatO[3] = {0, 0, 0};
      // The quad as triangles (a,b,c) and (a,c,d), each sample in at most
      // one of them and of the grid's micropolygons (MicroTriangle). They
      // and the flat colour are made at the first sample inside the
      // micropolygon's box: small micropolygons (seen edge-on, near the
      // silhouette) often have none.
      MicroTriangle tris[2];
      bool setUp = false;
      for (int py = py0; py <= py1; ++py)
        for (int px = px0; px <= px1; ++px) {
          const int base = ((py - rect_.y0) * w_ + (px - rect_.x0)) * spp_;
          // --- perf22: outside the micropolygon's box a sample is in
          // neither triangle: the pixel's samples inside it are gathered
          // without a branch (the test passes about half of them, a branch
          // on it mispredicts), then tested in order as before.
#if defined(__SSE2__)
          // --- perf22: four samples at a time: which lie in the box, then
          // which of those each triangle holds (MicroTriangle::Inside4); the
          // samples found go through InsertSample in order, as below.
          if (spp_ % 4 == 0) {
            for (int c = base; c < base + spp_; c += 4) {
              const __m128 X = _mm_loadu_ps(sxs + c), Y = _mm_loadu_ps(sys + c);
              const __m128 out = _mm_or_ps(_mm_or_ps(_mm_cmplt_ps(X, _mm_set1_ps(boxX0)), _mm_cmpgt_ps(X, _mm_set1_ps(boxX1))),
                                           _mm_or_ps(_mm_cmplt_ps(Y, _mm_set1_ps(boxY0)), _mm_cmpgt_ps(Y, _mm_set1_ps(boxY1))));
              const int in = ~_mm_movemask_ps(out) & 0xf;
              if (!in) continue;
              if (!setUp) {
                tris[0] = MicroTriangle(Pt(v[0]), Pt(v[1]), Pt(v[2])), tris[1] = MicroTriangle(Pt(v[0]), Pt(v[2]), Pt(v[3]));
                if (!smooth) FlatShade(g, v, flatC, flatO);
                setUp = true;
              }
              const int first = tris[0].Inside4(X, Y) & in;
              const int second = (in & ~first) ? tris[1].Inside4(X, Y) & in & ~first : 0;
              for (int bits = first | second; bits; bits &= bits - 1) {
                const int k = __builtin_ctz(unsigned(bits)), s = c + k, tri = (first >> k) & 1 ? 0 : 1;
                const int ia = v[0], ib = v[tri ? 2 : 1], ic = v[tri ? 3 : 2];
                float l0 = 0, l1 = 0, l2 = 0;
                (void)tris[tri].Weights(sxs[s], sys[s], &l0, &l1, &l2);
                const float z = l0 * g.P[size_t(ia) * 3 + 2] + l1 * g.P[size_t(ib) * 3 + 2] + l2 * g.P[size_t(ic) * 3 + 2];
                const int idx[3] = {ia, ib, ic};
                const float l[3] = {l0, l1, l2};
                InsertSample(g, s, z, idx, l, smooth ? nullptr : flatC, flatO);
              }
            }
            continue;
          }
#endif
          int inside = 0;
          for (int s = base; s < base + spp_; ++s) {
            const float x = sxs[s], y = sys[s];
            inBox[inside] = s;
            inside += !((x < boxX0) | (x > boxX1) | (y < boxY0) | (y > boxY1));
          }
          for (int k = 0; k < inside; ++k) {
            const int s = inBox[k];
            const float x = sxs[s], y = sys[s];
            if (!setUp) {
              tris[0] = MicroTriangle(Pt(v[0]), Pt(v[1]), Pt(v[2])), tris[1] = MicroTriangle(Pt(v[0]), Pt(v[2]), Pt(v[3]));
              if (!smooth) FlatShade(g, v, flatC, flatO);
              setUp = true;
            }
            for (int tri = 0; tri < 2; ++tri) {
              const int ia = v[0], ib = v[tri ? 2 : 1], ic = v[tri ? 3 : 2];
              float l0, l1, l2;
              if (!tris[tri].Weights(x, y, &l0, &l1, &l2)) continue;
              const float z = l0 * g.P[size_t(ia) * 3 + 2] + l1 * g.P[size_t(ib) * 3 + 2] + l2 * g.P[size_t(ic) * 3 + 2];
              const int idx[3] = {ia, ib, ic};
              const float l[3] = {l0, l1, l2};
              InsertSample(g, s, z, idx, l, smooth ? nullptr : flatC, flatO);
              break;
            }
          }
        }
    }
  }
}

// Constant shading: one colour per micropolygon (corners v), the mean of its corners.
void BucketRenderer::FlatShade(const Grid& g, const int v[4], float* c, float* o) {
  // Summed in locals (the same terms in the same order): through c and o
  // the compiler must assume they alias the grid's colours.
  const float *ci = g.Ci.data(), *oi = g.Oi.data();
  float sc[3] = {c[0], c[1], c[2]}, so[3] = {o[0], o[1], o[2]};
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 3; ++i) {
      sc[i] += 0.25f * ci[size_t(v[k]) * 3 + i];
      so[i] += 0.25f * oi[size_t(v[k]) * 3 + i];
    }
  for (int i = 0; i < 3; ++i) c[i] = sc[i], o[i] = so[i];
  for (int i = 0; i < aovComps_; ++i) {
    aovFlat_[size_t(i)] = 0;
    for (int k = 0; k < 4; ++k) aovFlat_[size_t(i)] += 0.25f * g.aov[size_t(v[k]) * aovComps_ + i];
  }
}

// A sample inside the triangle of grid points idx with weights l at depth
// z: colour, opacity and output variables interpolated (flatC null) or the
// micropolygon's flat ones.
void BucketRenderer::InsertSample(const Grid& g, int s, float z, const int idx[3], const float l[3], const float* flatC,
                                  const float* flatO) {
  // Behind the sample's nearest opaque fragment Insert keeps nothing
  // (unless it tracks the two nearest surfaces): the colour is not
  // interpolated for it (about half the hits of Aqsis' microbe).
  if (z1_.empty() && z >= opaqueZ_[size_t(s)]) return;
  if (!o_.clipPlanes.empty() && Clipped(sx_[size_t(s)], sy_[size_t(s)], z)) return;
  if (flatC) return Insert(s, z, flatC, flatO, aovFlat_.data());
  float c[3], op[3];
  for (int k = 0; k < 3; ++k) {
    c[k] = l[0] * g.Ci[size_t(idx[0]) * 3 + k] + l[1] * g.Ci[size_t(idx[1]) * 3 + k] + l[2] * g.Ci[size_t(idx[2]) * 3 + k];
    op[k] = l[0] * g.Oi[size_t(idx[0]) * 3 + k] + l[1] * g.Oi[size_t(idx[1]) * 3 + k] + l[2] * g.Oi[size_t(idx[2]) * 3 + k];
  }
  const size_t K = size_t(aovComps_);
  for (size_t k = 0; k < K; ++k)
    aovTmp_[k] = l[0] * g.aov[size_t(idx[0]) * K + k] + l[1] * g.aov[size_t(idx[1]) * K + k] + l[2] * g.aov[size_t(idx[2]) * K + k];
  Insert(s, z, c, op, aovTmp_.data());
}

// A cheap and conservative test of a moving micropolygon against a sample
// of time t in a shutter interval [ta, tb] during which its corners move
// along straight lines in camera space (no motion key inside): each corner
// is placed by interpolating its raster positions at the interval's ends,
// which is off the true (perspective) position by at most a quarter of
// |dz| / z of its raster travel, and moved by the lens point through the
// circle of confusion the corner has at one end or the other (the shift is
// monotonic in time). A sample outside the box of those places, grown by
// their errors, misses the micropolygon; the exact test projects the
// corners at the sample's time, which costs a division per coordinate.
struct QuickReject {
  bool usable = false, lens = false;
  double x0[4], dx[4], y0[4], dy[4], err[4][2], shiftA[4], shiftB[4];
  double ta = 0, invSpan = 0;
  template <typename EdgePoint>
  void Set(const EdgePoint* a, const EdgePoint* b, const int v[4], float tA, float tB) {
    ta = tA, invSpan = tB > tA ? 1.0 / (double(tB) - double(tA)) : 0;
    for (int c = 0; c < 4; ++c) {
      const EdgePoint &p = a[v[c]], &q = b[v[c]];
      x0[c] = p.x, dx[c] = q.x - p.x, y0[c] = p.y, dy[c] = q.y - p.y;
      const double bend = 0.25 * std::abs(q.z - p.z) / std::min(std::abs(p.z), std::abs(q.z));
      const double pad = 1e-3 + 1e-9 * (std::abs(p.x) + std::abs(p.y) + std::abs(q.x) + std::abs(q.y));
      err[c][0] = bend * std::abs(dx[c]) + pad, err[c][1] = bend * std::abs(dy[c]) + pad;
      shiftA[c] = p.shift, shiftB[c] = q.shift;
      lens = lens || p.shift != 0 || q.shift != 0;
    }
  }
  // The box Misses tests against, bounded on each axis (0: x, 1: y) by
  // lines in u: its least coordinate at u is at least lo + u * dLo, its
  // greatest at most hi + u * dHi (each corner's place is a line in u, and
  // lens shifts move it by at most lensPad, the largest shift times the
  // axis' raster scale of a unit shift).
  double lo[2], dLo[2], hi[2], dHi[2];
  void SetAxisBounds(double xScale, double yScale) {
    double shift = 0;
    for (int c = 0; c < 4 && lens; ++c) shift = std::max({shift, std::abs(shiftA[c]), std::abs(shiftB[c])});
    const double* start[2] = {x0, y0};
    const double* step[2] = {dx, dy};
    for (int a = 0; a < 2; ++a) {
      const double lensPad = shift * std::abs(a ? yScale : xScale);
      lo[a] = dLo[a] = 1e300, hi[a] = dHi[a] = -1e300;
      for (int c = 0; c < 4; ++c) {
        lo[a] = std::min(lo[a], start[a][c] - err[c][a] - lensPad), hi[a] = std::max(hi[a], start[a][c] + err[c][a] + lensPad);
        dLo[a] = std::min(dLo[a], step[a][c]), dHi[a] = std::max(dHi[a], step[a][c]);
      }
    }
  }
  // lx, ly: the sample's lens point times the raster scale of a unit shift.
  bool Misses(float x, float y, float t, double lx, double ly) const {
    const double u = std::clamp((double(t) - ta) * invSpan, 0.0, 1.0);
    double minX = 1e300, maxX = -1e300, minY = 1e300, maxY = -1e300;
    if (!lens) {
      for (int c = 0; c < 4; ++c) {
        const double cx = x0[c] + u * dx[c], cy = y0[c] + u * dy[c];
        minX = std::min(minX, cx - err[c][0]), maxX = std::max(maxX, cx + err[c][0]);
        minY = std::min(minY, cy - err[c][1]), maxY = std::max(maxY, cy + err[c][1]);
      }
      return x < minX || x > maxX || y < minY || y > maxY;
    }
    for (int c = 0; c < 4; ++c) {
      const double sxa = shiftA[c] * lx, sxb = shiftB[c] * lx, sya = shiftA[c] * ly, syb = shiftB[c] * ly;
      const double cx = x0[c] + u * dx[c], cy = y0[c] + u * dy[c];
      minX = std::min(minX, cx - err[c][0] + std::min(sxa, sxb)), maxX = std::max(maxX, cx + err[c][0] + std::max(sxa, sxb));
      minY = std::min(minY, cy - err[c][1] + std::min(sya, syb)), maxY = std::max(maxY, cy + err[c][1] + std::max(sya, syb));
    }
    return x < minX || x > maxX || y < minY || y > maxY;
  }
};

// Micropolygons that move (motion blur) or blur (depth of field): each
// sample sees the corners where they are at its time, through its point on
// the lens (shading stays that of the first time, as Reyes does). A moving
// grid's shutter is cut into intervals of whole time strata (a power of two,
// at most kTimeStrata, the count its cost model below finds cheapest); each
// interval is visited over the micropolygon's
// raster bound during it (exact: a point moving along a line in camera space
// moves along a line on screen; motion keys inside the interval are corners
// of the path) grown by the largest circle of confusion of its corners then,
// and only by the samples of its strata (timeOrder_). Every sample is still
// tested once per micropolygon with the same arithmetic, so how the shutter
// is cut does not change the image.
void BucketRenderer::SampleBlurredGrid(const Grid& g) {
  const int keys = g.motionTimes.empty() ? 1 : int(g.motionTimes.size());
  const bool oneSided = g.attributes->OneSided();
  const bool smooth = g.attributes->smoothShading;
  const double xScale = cam_.xRes / (cam_.screen[1] - cam_.screen[0]);
  const double yScale = cam_.yRes / (cam_.screen[3] - cam_.screen[2]);
  const double invFocus = dofScale_ > 0 ? 1.0 / o_.focalDistance : 0;
  const float open = o_.shutter[0], close = blurred_ ? o_.shutter[1] : o_.shutter[0];
  const bool moving = keys > 1 && !timeStart_.empty();  // samples ordered by time stratum
  keyP_.resize(size_t(keys) * 4);
  // Where time t falls among the keys: between key k and k + 1 at
  // fraction f, or (f < 0) at key k itself. Found once per sample for the
  // four corners.
  struct KeyTime {
    int k;
    double f;
  };
  auto keyTimeAt = [&](float t) {
    if (keys == 1 || t <= g.motionTimes[0]) return KeyTime{0, -1};
    if (t >= g.motionTimes.back()) return KeyTime{keys - 1, -1};
    int k = 0;
    while (k + 2 < keys && t >= g.motionTimes[size_t(k) + 1]) ++k;
    return KeyTime{k, (t - g.motionTimes[size_t(k)]) / (g.motionTimes[size_t(k) + 1] - g.motionTimes[size_t(k)])};
  };
  // Corner c of the current micropolygon then (linear between keys).
  auto cornerWhen = [&](const KeyTime& at, int c) {
    if (at.f < 0) return keyP_[size_t(at.k) * 4 + c];
    return keyP_[size_t(at.k) * 4 + c] * (1 - at.f) + keyP_[size_t(at.k + 1) * 4 + c] * at.f;
  };
  auto cornerAt = [&](float t, int c) { return cornerWhen(keyTimeAt(t), c); };
  // The corners at time t projected: their box grown into *box (x0, y0, x1,
  // y1), their largest circle of confusion into *coc; true when one is
  // behind the eye.
  auto addCornersAt = [&](float t, double box[4], double* coc) {
    bool behindEye = false;
    for (int c = 0; c < 4; ++c) {
      const DVec3 P = cornerAt(t, c);
      if (cam_.perspective && P.z <= kEyePlane) behindEye = true;
      const DVec3 q = cam_.ToRaster(P);
      box[0] = std::min(box[0], q.x), box[1] = std::min(box[1], q.y);
      box[2] = std::max(box[2], q.x), box[3] = std::max(box[3], q.y);
      if (dofScale_ > 0) *coc = std::max(*coc, dofScale_ * std::abs(invFocus - 1 / P.z));
    }
    return behindEye;
  };
  // Moving: the grid's points projected at the ends of the intervals, once
  // per grid (each point is a corner of up to four micropolygons).
  const size_t nPoints = size_t(g.Size()), pixels = size_t(w_) * h_;
  int gridIntervals = 1;
  if (moving) {
    const auto projectRow = [&](float t, size_t row) {
      for (size_t p = 0; p < nPoints; ++p) {
        for (int k = 0; k < keys; ++k) {
          const std::vector<float>& a = k == 0 ? g.P : g.motionP[size_t(k - 1)];
          keyP_[size_t(k) * 4] = DVec3(a[p * 3], a[p * 3 + 1], a[p * 3 + 2]);
        }
        // Corner 0 of keyP_ holds point p's keys, so cornerAt's corner 0 is p.
        const DVec3 P = cornerAt(t, 0);
        const DVec3 q = cam_.ToRaster(P);
        const double shift = dofScale_ > 0 ? dofScale_ * (invFocus - 1 / P.z) : 0;
        edgePoints_[row * nPoints + p] = {q.x, q.y, P.z, shift, cam_.perspective && P.z <= kEyePlane};
      }
    };
    edgePoints_.resize(2 * nPoints);
    projectRow(stratumEdge_[0], 0), projectRow(stratumEdge_[kTimeStrata], 1);
    double travelX = 0, travelY = 0, blur = 0, x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (size_t p = 0; p < nPoints; ++p) {
      const EdgePoint &a = edgePoints_[p], &b = edgePoints_[nPoints + p];
      travelX = std::max(travelX, std::abs(b.x - a.x)), travelY = std::max(travelY, std::abs(b.y - a.y));
      blur = std::max({blur, std::abs(a.shift), std::abs(b.shift)});
      x0 = std::min(x0, a.x), x1 = std::max(x1, a.x), y0 = std::min(y0, a.y), y1 = std::max(y1, a.y);
    }
    // A micropolygon's box during one of n intervals, in pixels: its size,
    // a pixel, its circle of confusion and 1/n of its travel on each axis.
    // The count costs n bounds (kIntervalCost pixel visits each) plus
    // the pixels of n boxes plus the samples in them (spp / n a pixel).
    const double micropolygon = std::max(x1 - x0, y1 - y0) / std::max(1, std::max(g.nu, g.nv) - 1);
    const double wx = micropolygon + 1 + 2 * blur * std::abs(xScale), wy = micropolygon + 1 + 2 * blur * std::abs(yScale);
    const auto cost = [&](int n) {
      const double box = (wx + travelX / n) * (wy + travelY / n);
      return n * kIntervalCost + n * box + box * spp_;
    };
    while (gridIntervals < kTimeStrata && cost(2 * gridIntervals) < cost(gridIntervals)) gridIntervals *= 2;
    edgePoints_.resize(size_t(gridIntervals + 1) * nPoints);
    std::copy(edgePoints_.begin() + ptrdiff_t(nPoints), edgePoints_.begin() + ptrdiff_t(2 * nPoints),
              edgePoints_.begin() + ptrdiff_t(size_t(gridIntervals) * nPoints));
    for (int e = 1; e < gridIntervals; ++e) projectRow(stratumEdge_[size_t(e * kTimeStrata / gridIntervals)], size_t(e));
  }
  for (int j = 0; j + 1 < g.nv; ++j)
    for (int i = 0; i + 1 < g.nu; ++i) {
      const int v[4] = {j * g.nu + i, j * g.nu + i + 1, (j + 1) * g.nu + i + 1, (j + 1) * g.nu + i};
      if (oneSided && FacesAway(g, v[0]) && FacesAway(g, v[1]) && FacesAway(g, v[2]) && FacesAway(g, v[3])) continue;
      for (int k = 0; k < keys; ++k)
        for (int c = 0; c < 4; ++c) {
          const std::vector<float>& a = k == 0 ? g.P : g.motionP[size_t(k - 1)];
          keyP_[size_t(k) * 4 + c] = DVec3(a[size_t(v[c]) * 3], a[size_t(v[c]) * 3 + 1], a[size_t(v[c]) * 3 + 2]);
        }
      // Without motion the corners are the same at every time: their raster
      // positions and lens shifts are computed once per micropolygon, not
      // once per sample (the same arithmetic, so the same bits).
      DVec3 still[4];
      double stillShift[4] = {0, 0, 0, 0};
      if (keys == 1)
        for (int c = 0; c < 4; ++c) {
          const DVec3& P = keyP_[size_t(c)];
          still[c] = cam_.ToRaster(P);
          if (dofScale_ > 0 && blurred_) stillShift[c] = dofScale_ * (invFocus - 1 / P.z);
        }
      // A sample whose nearest opaque depth is at or before the floor keeps
      // nothing of a still micropolygon: it skips the exact test (blurdepth.h).
      LazyDepthFloor stillFloor;
      if (keys == 1 && z1_.empty()) {
        double p[4][2], k[4][2];
        float z[4];
        for (int c = 0; c < 4; ++c)
          p[c][0] = still[c].x, p[c][1] = still[c].y, k[c][0] = stillShift[c] * xScale, k[c][1] = -stillShift[c] * yScale,
          z[c] = float(keyP_[size_t(c)].z);
        stillFloor.Set(p, k, z, 0);
      }
      // The intervals: strata [iv * kTimeStrata / intervals, (iv + 1) *
      // kTimeStrata / intervals) when moving, else the one whole shutter.
      const int intervals = moving ? gridIntervals : 1, strataPerInterval = kTimeStrata / intervals;
      float flatC[3] = {0, 0, 0}, flatO[3] = {0, 0, 0};
      bool flatDone = false;
      for (int iv = 0; iv < intervals; ++iv) {
        const int sa = iv * strataPerInterval, sb = sa + strataPerInterval;
        const float ta = moving ? stratumEdge_[size_t(sa)] : open, tb = moving ? stratumEdge_[size_t(sb)] : close;
        double box[4] = {1e300, 1e300, -1e300, -1e300}, coc = 0;
        bool behindEye = false;
        QuickReject quick;
        if (!moving) {
          behindEye = addCornersAt(ta, box, &coc);
          behindEye = addCornersAt(tb, box, &coc) || behindEye;
        } else {
          for (size_t row : {size_t(iv) * nPoints, size_t(iv + 1) * nPoints})
            for (int c = 0; c < 4; ++c) {
              const EdgePoint& q = edgePoints_[row + size_t(v[c])];
              box[0] = std::min(box[0], q.x), box[1] = std::min(box[1], q.y);
              box[2] = std::max(box[2], q.x), box[3] = std::max(box[3], q.y);
              coc = std::max(coc, std::abs(q.shift)), behindEye = behindEye || q.behindEye;
            }
          quick.usable = true;
          for (int k = 0; k < keys; ++k)  // the path's corners inside the interval
            if (g.motionTimes[size_t(k)] > ta && g.motionTimes[size_t(k)] < tb) {
              behindEye = addCornersAt(g.motionTimes[size_t(k)], box, &coc) || behindEye;
              quick.usable = false;
            }
        }
        if (behindEye) continue;
        const double minX = box[0] - coc * xScale, maxX = box[2] + coc * xScale;
        const double minY = box[1] - coc * yScale, maxY = box[3] + coc * yScale;
        if (!rect_.Overlaps(minX, minY, maxX, maxY)) continue;
        if (quick.usable) quick.Set(&edgePoints_[size_t(iv) * nPoints], &edgePoints_[size_t(iv + 1) * nPoints], v, ta, tb);
        // A moving micropolygon's floor over the interval (blurdepth.h):
        // its corners move along the lines QuickReject bounds, give or take
        // their bend, at depths between those of the interval's ends.
        LazyDepthFloor movingFloor;
        if (quick.usable && dofScale_ == 0 && z1_.empty()) {
          double p[4][2], k[4][2], bend = 0;
          float z[4];
          const EdgePoint *a = &edgePoints_[size_t(iv) * nPoints], *b = &edgePoints_[size_t(iv + 1) * nPoints];
          for (int c = 0; c < 4; ++c) {
            p[c][0] = quick.x0[c] + 0.5 * quick.dx[c], k[c][0] = 0.5 * quick.dx[c];
            p[c][1] = quick.y0[c] + 0.5 * quick.dy[c], k[c][1] = 0.5 * quick.dy[c];
            bend = std::max({bend, quick.err[c][0], quick.err[c][1]});
            z[c] = std::nextafter(std::min(float(a[v[c]].z), float(b[v[c]].z)), -FLT_MAX);
          }
          movingFloor.Set(p, k, z, bend);
        }
        LazyDepthFloor& hideFloor = keys == 1 ? stillFloor : movingFloor;
        const int px0 = ClampedPixel(minX, rect_.x0, rect_.x1), px1 = ClampedPixel(maxX, rect_.x0 - 1, rect_.x1 - 1);
        const int py0 = ClampedPixel(minY, rect_.y0, rect_.y1), py1 = ClampedPixel(maxY, rect_.y0 - 1, rect_.y1 - 1);
        if (!smooth && !flatDone) FlatShade(g, v, flatC, flatO), flatDone = true;
        // Samples outside the interval's box (padded for rounding) cannot
        // see the micropolygon (tested on the positions in time order).
        const float bx0 = float(minX - 1e-3), bx1 = float(maxX + 1e-3), by0 = float(minY - 1e-3), by1 = float(maxY + 1e-3);
        // Sample s at (x, y), time t and lens point (lensX, lensY): the
        // callers pass what they hold at hand, so that the sample's own
        // arrays are read only where it has nothing nearer.
        auto testSampleAt = [&](int s, float x, float y, float t, float lensX, float lensY) __attribute__((always_inline)) {
          if (hideFloor.Hides(opaqueZ_[size_t(s)])) return;
          if (quick.usable && quick.Misses(x, y, t, lensX * xScale, -lensY * yScale)) return;
          RasterPoint pts[4];
          float zs[4];
          for (int c = 0; c < 4 && keys == 1; ++c) {
            DVec3 q = still[c];
            if (dofScale_ > 0 && blurred_) {
              const double d = stillShift[c];
              q.x += d * lensX * xScale, q.y -= d * lensY * yScale;
            }
            pts[c] = {float(q.x), float(q.y)}, zs[c] = float(keyP_[size_t(c)].z);
          }
          const KeyTime when = keys > 1 ? keyTimeAt(t) : KeyTime{0, -1};
          for (int c = 0; c < 4 && keys > 1; ++c) {
            const DVec3 P = cornerWhen(when, c);
            DVec3 q = cam_.ToRaster(P);
            if (dofScale_ > 0 && blurred_) {
              const double d = dofScale_ * (invFocus - 1 / P.z);
              q.x += d * lensX * xScale, q.y -= d * lensY * yScale;
            }
            pts[c] = {float(q.x), float(q.y)}, zs[c] = float(P.z);
          }
          // Most samples of a wide blur miss the shifted micropolygon:
          // outside its box they cannot be in either triangle.
          if (x < std::min(std::min(pts[0].x, pts[1].x), std::min(pts[2].x, pts[3].x)) ||
              x > std::max(std::max(pts[0].x, pts[1].x), std::max(pts[2].x, pts[3].x)) ||
              y < std::min(std::min(pts[0].y, pts[1].y), std::min(pts[2].y, pts[3].y)) ||
              y > std::max(std::max(pts[0].y, pts[1].y), std::max(pts[2].y, pts[3].y)))
            return;
          for (int tri = 0; tri < 2; ++tri) {
            const int b = tri ? 2 : 1, c = tri ? 3 : 2;
            float l[3];
            if (!FillWeights(pts[0], pts[b], pts[c], x, y, &l[0], &l[1], &l[2])) continue;
            const int idx[3] = {v[0], v[b], v[c]};
            const float z = l[0] * zs[0] + l[1] * zs[b] + l[2] * zs[c];
            InsertSample(g, s, z, idx, l, smooth ? nullptr : flatC, flatO);
            break;
          }
        };
        // (Times and lens points exist only when blurred_.)
        auto testSample = [&](int s) __attribute__((always_inline)) {
          testSampleAt(s, sx_[size_t(s)], sy_[size_t(s)], blurred_ ? time_[size_t(s)] : open,
                       blurred_ ? lensX_[size_t(s)] : 0.f, blurred_ ? lensY_[size_t(s)] : 0.f);
        };
        if (keys == 1 && dofScale_ > 0 && blurred_) {
          // Depth of field without motion: for each lens region only the
          // pixels the micropolygon reaches through the part of the lens
          // the region's samples use, and of those only the samples whose
          // lens position lies there and that the cheap footprint test
          // keeps (the whole circle of confusion for every sample would
          // make the work grow with its area). A sample meets the same test
          // as below, and each sample is still tested once per
          // micropolygon, so the image is the same.
          double corners[4][2], shifts[4][2];
          for (int c = 0; c < 4; ++c)
            corners[c][0] = still[c].x, corners[c][1] = still[c].y,
            shifts[c][0] = stillShift[c] * xScale, shifts[c][1] = -stillShift[c] * yScale;
          LensFootprint footprint;
          footprint.Set(corners, shifts);
          // A region's box is that of its lens column on x and of its lens
          // row on y (a little wider than its own: the pixel ranges are
          // found once per column and row, not once per region).
          constexpr int kRegions = LensRegions::kRegions;
          int q0[2][kRegions], q1[2][kRegions];  // per axis, per lens column (x) or row (y); empty when q0 > q1
          const int lo[2] = {px0, py0}, hi[2] = {px1, py1}, rectLo[2] = {rect_.x0, rect_.y0}, rectHi[2] = {rect_.x1, rect_.y1};
          for (int axis = 0; axis < 2; ++axis)
            for (int i = 0; i < kRegions; ++i) {
              float l0, l1;
              q0[axis][i] = 1, q1[axis][i] = 0;
              if (!(axis ? lens_.RowBounds(i, &l0, &l1) : lens_.ColumnBounds(i, &l0, &l1))) continue;
              double b0 = 1e300, b1 = -1e300;
              for (int c = 0; c < 4; ++c) {
                const double k = shifts[c][axis];
                b0 = std::min(b0, corners[c][axis] + std::min(k * l0, k * l1));
                b1 = std::max(b1, corners[c][axis] + std::max(k * l0, k * l1));
              }
              b0 -= footprint.pad, b1 += footprint.pad;
              if (!(b1 >= rectLo[axis] && b0 < rectHi[axis])) continue;
              q0[axis][i] = ClampedPixel(b0, lo[axis], hi[axis] + 1), q1[axis][i] = ClampedPixel(b1, lo[axis] - 1, hi[axis]);
            }
          for (int ry = 0; ry < kRegions; ++ry) {
            if (q0[1][ry] > q1[1][ry]) continue;
            for (int rx = 0; rx < kRegions; ++rx) {
              const int region = rx + kRegions * ry;
              if (q0[0][rx] > q1[0][rx] || lens_.Empty(region)) continue;
              // Without motion the time is not looked at (quick is not used).
              lens_.ForCandidates(region, q0[0][rx], q1[0][rx], q0[1][ry], q1[1][ry], footprint,
                                  [&](int s, float x, float y, float lensX, float lensY) __attribute__((always_inline)) {
                                    testSampleAt(s, x, y, open, lensX, lensY);
                                  });
            }
          }
          continue;
        }
        if (moving) {
          const int* first = &timeStart_[size_t(sa) * pixels];
          const int* last = &timeStart_[size_t(sb) * pixels];
          // The samples of the interval's strata in its box and, where the
          // cheap rejection holds, in its box at their own time as bounded
          // by lines in time (QuickReject::SetAxisBounds, grown by kLinePad
          // for rounding), gathered without a branch (a branch on a test
          // that passes about half the samples mispredicts); they go through
          // testSample in order. Both tests are conservative: the same
          // samples are found, in the same order, so the image is the same.
          double lo[2] = {-1e300, -1e300}, dLo[2] = {0, 0}, hi[2] = {1e300, 1e300}, dHi[2] = {0, 0};
          if (quick.usable) {
            quick.SetAxisBounds(xScale, yScale);
            for (int axis = 0; axis < 2; ++axis)
              lo[axis] = quick.lo[axis] - kLinePad, dLo[axis] = quick.dLo[axis], hi[axis] = quick.hi[axis] + kLinePad,
              dHi[axis] = quick.dHi[axis];
          }
          // The tests in float, grown by a pad far beyond their rounding
          // (the lines' u is off by a few float ulps of 1): still
          // conservative, so the same samples reach testSampleAt.
          float lineLo[2], lineDLo[2], lineHi[2], lineDHi[2];
          for (int axis = 0; axis < 2; ++axis) {
            const double pad = quick.usable ? 1e-6 * (std::abs(lo[axis]) + std::abs(hi[axis]) + std::abs(dLo[axis]) +
                                                      std::abs(dHi[axis]))
                                            : 0;
            lineLo[axis] = float(lo[axis] - pad), lineHi[axis] = float(hi[axis] + pad);
            lineDLo[axis] = float(dLo[axis]), lineDHi[axis] = float(dHi[axis]);
          }
          const float tA = ta, invSpan = quick.usable ? float(quick.invSpan) : 0.f;
          // Every pixel's passes are gathered first (blurlanes.h: a pixel
          // holds about one sample of the interval), then tested in order.
          candidates_.resize(pixels * size_t(spp_) + kSampleLanes);
          int* candidates = candidates_.data();
          int n = 0;
#ifdef __SSE2__
          const __m128 vbx0 = _mm_set1_ps(bx0), vbx1 = _mm_set1_ps(bx1), vby0 = _mm_set1_ps(by0), vby1 = _mm_set1_ps(by1);
          const __m128 vLoX = _mm_set1_ps(lineLo[0]), vDLoX = _mm_set1_ps(lineDLo[0]), vHiX = _mm_set1_ps(lineHi[0]),
                       vDHiX = _mm_set1_ps(lineDHi[0]);
          const __m128 vLoY = _mm_set1_ps(lineLo[1]), vDLoY = _mm_set1_ps(lineDLo[1]), vHiY = _mm_set1_ps(lineHi[1]),
                       vDHiY = _mm_set1_ps(lineDHi[1]);
          const __m128 vtA = _mm_set1_ps(tA), vInvSpan = _mm_set1_ps(invSpan), zero = _mm_setzero_ps(), one = _mm_set1_ps(1);
#endif
          for (int py = py0; py <= py1; ++py)
            for (int px = px0; px <= px1; ++px) {
              const size_t at = size_t(py - rect_.y0) * w_ + (px - rect_.x0);
              const int end = last[at];
              for (int k = first[at]; k < end; k += kSampleLanes) {
#ifdef __SSE2__
                const __m128 x = _mm_loadu_ps(&timeX_[size_t(k)]), y = _mm_loadu_ps(&timeY_[size_t(k)]);
                const __m128 u = _mm_min_ps(_mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(&timeT_[size_t(k)]), vtA), vInvSpan), zero), one);
                __m128 in = _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(x, vbx0), _mm_cmple_ps(x, vbx1)),
                                       _mm_and_ps(_mm_cmpge_ps(y, vby0), _mm_cmple_ps(y, vby1)));
                in = _mm_and_ps(in, _mm_and_ps(_mm_cmpge_ps(x, _mm_add_ps(vLoX, _mm_mul_ps(u, vDLoX))),
                                               _mm_cmple_ps(x, _mm_add_ps(vHiX, _mm_mul_ps(u, vDHiX)))));
                in = _mm_and_ps(in, _mm_and_ps(_mm_cmpge_ps(y, _mm_add_ps(vLoY, _mm_mul_ps(u, vDLoY))),
                                               _mm_cmple_ps(y, _mm_add_ps(vHiY, _mm_mul_ps(u, vDHiY)))));
                n = AppendLanes(candidates, n, k, _mm_movemask_ps(in) & FirstLanes(end - k));
#else
                for (int j = 0; j < kSampleLanes; ++j) {
                  const size_t i = size_t(k + j);
                  const float x = timeX_[i], y = timeY_[i], u = std::clamp((timeT_[i] - tA) * invSpan, 0.f, 1.f);
                  candidates[n] = k + j;
                  n += (k + j < end) & (x >= bx0) & (x <= bx1) & (y >= by0) & (y <= by1) &
                       (x >= lineLo[0] + u * lineDLo[0]) & (x <= lineHi[0] + u * lineDHi[0]) &
                       (y >= lineLo[1] + u * lineDLo[1]) & (y <= lineHi[1] + u * lineDHi[1]);
                }
#endif
              }
            }
          // The positions and time at hand in time order; the lens point
          // only where there is depth of field (0 otherwise).
          for (int i = 0; i < n; ++i) {
            const size_t k = size_t(candidates[i]);
            const int s = timeOrder_[k];
            testSampleAt(s, timeX_[k], timeY_[k], timeT_[k], dofScale_ > 0 ? lensX_[size_t(s)] : 0.f,
                         dofScale_ > 0 ? lensY_[size_t(s)] : 0.f);
          }
          continue;
        }
        for (int py = py0; py <= py1; ++py)
          for (int px = px0; px <= px1; ++px) {
            const int base = ((py - rect_.y0) * w_ + (px - rect_.x0)) * spp_;
            for (int s = base; s < base + spp_; ++s) testSample(s);
          }
      }
    }
}


void BucketRenderer::Resolve() {
  const size_t n = sx_.size();
  color_.assign(n * 3, 0.f), alpha_.assign(n, 0.f), depth_.assign(n, FLT_MAX);
  aovResolved_.assign(n * size_t(aovComps_), 0.f);
  for (size_t s = 0; s < n; ++s) {
    scratch_.clear();
    for (int f = head_[s]; f >= 0; f = frags_[size_t(f)].next)
      if (frags_[size_t(f)].z <= opaqueZ_[s]) scratch_.push_back(f);
    if (scratch_.empty()) continue;
    // Nearest first; equal depths in the order they were drawn (indices grow).
    std::sort(scratch_.begin(), scratch_.end(), [&](int a, int b) {
      const float za = frags_[size_t(a)].z, zb = frags_[size_t(b)].z;
      return za < zb || (za == zb && a < b);
    });
    // --- cracks: only the composite solids' boundaries stay (csg.h).
    if (solidFrags_) {
      KeepCsgBoundary(scratch_, [&](int f) { return frags_[size_t(f)].solid; }, csgInside_);
      if (!z1_.empty())
        for (int f : scratch_)
          if (frags_[size_t(f)].solid) TrackSurfaces(int(s), frags_[size_t(f)].z);
      if (scratch_.empty()) continue;
    }
    // a: how much of what lies behind is hidden; alpha: how much of that
    // the image holds (matte fragments hide without adding to it).
    float c[3] = {0, 0, 0}, a[3] = {0, 0, 0}, alpha[3] = {0, 0, 0};
    for (int f : scratch_) {
      const Fragment& fr = frags_[size_t(f)];
      for (int k = 0; k < 3; ++k) {
        if (!fr.matte) {
          c[k] += (1 - a[k]) * fr.c[k];
          alpha[k] += (1 - a[k]) * fr.o[k];
        }
        a[k] += (1 - a[k]) * fr.o[k];
      }
      if (a[0] >= 1 && a[1] >= 1 && a[2] >= 1) break;
    }
    for (int k = 0; k < 3; ++k) color_[s * 3 + k] = c[k];
    alpha_[s] = (alpha[0] + alpha[1] + alpha[2]) / 3;
    depth_[s] = frags_[size_t(scratch_[0])].z;
    if (aovComps_ > 0) ResolveAov(int(s));
  }
  if (!z1_.empty())
    for (size_t s = 0; s < n; ++s) depth_[s] = z2_[s] == FLT_MAX ? FLT_MAX : 0.5f * (z1_[s] + z2_[s]);
}

void BucketRenderer::Filter(FrameImage& img) {
  FilterWith(o_.filter, img.rgba, img.aov, img);
  for (FrameImage::Layer& layer : img.layers) FilterWith(layer.filter, layer.rgba, layer.aov, img);
  // Depth: from the pixel's own samples, by the depth filter.
  for (int y = own_.y0; y < own_.y1; ++y)
    for (int x = own_.x0; x < own_.x1; ++x)
      img.z[size_t(y - img.yOrigin) * img.width + (x - img.xOrigin)] =
          PixelDepth(((y - rect_.y0) * w_ + (x - rect_.x0)) * spp_);
}

// Colour and output variables of the bucket's own pixels through filter f.
const FilterTable& BucketRenderer::TableOf(const PixelFilter& f) {
  for (const auto& [filter, table] : filterTables_)
    if (filter == &f) return table;
  return filterTables_.emplace_back(&f, FilterTable(f)).second;
}

// Scattered from the samples: each sample adds itself to the sums of the
// own pixels whose filter reaches it (with a separable filter, the sample's
// per-axis factors looked up once per column and row, 3 + 3 for the
// default gaussian, not once per pixel). The samples go in the order a
// pixel gathering its samples would visit them (rows, then columns, then
// the pixel's samples), so every pixel's sums take the same terms in the
// same order: the same bits as a gather, for a fraction of the visits (a
// gather visits the samples of (2 mx + 1) (2 my + 1) pixels per pixel, most
// outside the gaussian's ellipse).
void BucketRenderer::FilterWith(const PixelFilter& f, std::vector<float>& rgba, std::vector<float>& aov,
                                const FrameImage& img) {
  const int mx = int(std::ceil(f.xWidth * 0.5f)), my = int(std::ceil(f.yWidth * 0.5f));
  const FilterTable& table = TableOf(f);
  const int ow = own_.x1 - own_.x0, oh = own_.y1 - own_.y0;
  const size_t stride = 5 + size_t(aovComps_);  // colour, alpha, the weights' sum, output variables
  filterSum_.assign(size_t(ow) * oh * stride, 0.0);
  factorX_.resize(size_t(2 * mx + 1)), columnX_.resize(size_t(2 * mx + 1));
  double* const sums = filterSum_.data();
  const float *const color = color_.data(), *const alpha = alpha_.data(), *const aovs = aovResolved_.data();
  const int comps = aovComps_;
  for (int py = std::max(rect_.y0, own_.y0 - my); py < std::min(rect_.y1, own_.y1 + my); ++py) {
    const int y0 = std::max(own_.y0, py - my), y1 = std::min(own_.y1 - 1, py + my);
    for (int px = std::max(rect_.x0, own_.x0 - mx); px < std::min(rect_.x1, own_.x1 + mx); ++px) {
      const int x0 = std::max(own_.x0, px - mx), x1 = std::min(own_.x1 - 1, px + mx);
      const int base = ((py - rect_.y0) * w_ + (px - rect_.x0)) * spp_;
      for (int s = base; s < base + spp_; ++s) {
        const float sx = sx_[size_t(s)], sy = sy_[size_t(s)];
        if (!Live(sx, sy)) continue;  // --- perf22: no filter weighs it (SetLiveRegion)
        const double c0 = color[size_t(s) * 3], c1 = color[size_t(s) * 3 + 1], c2 = color[size_t(s) * 3 + 2];
        const double a = alpha[size_t(s)];
        const auto add = [&](int x, int y, float w) {
          double* sum = sums + (size_t(y - own_.y0) * ow + (x - own_.x0)) * stride;
          const double dw = w;
          sum[0] += dw * c0, sum[1] += dw * c1, sum[2] += dw * c2, sum[3] += dw * a, sum[4] += dw;
          for (int k = 0; k < comps; ++k) sum[5 + k] += dw * aovs[size_t(s) * comps + k];
        };
        if (!table.Separable()) {
          for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x)
              if (const float w = table(sx - (x + 0.5f), sy - (y + 0.5f)); w != 0) add(x, y, w);
          continue;
        }
        // The columns with a factor (a weight of 0 adds nothing), in order.
        int columns = 0;
        for (int x = x0; x <= x1; ++x) {
          const FilterTable::Factor fx = table.FactorX(sx - (x + 0.5f));
          if (fx.f != 0) factorX_[size_t(columns)] = fx, columnX_[size_t(columns++)] = x;
        }
        if (columns == 0) continue;
        for (int y = y0; y <= y1; ++y) {
          const FilterTable::Factor fy = table.FactorY(sy - (y + 0.5f));
          if (fy.f == 0) continue;  // every weight of the row is 0
          for (int c = 0; c < columns; ++c)
            if (const float w = table.Combine(factorX_[size_t(c)], fy); w != 0) add(columnX_[size_t(c)], y, w);
        }
      }
    }
  }
  for (int y = own_.y0; y < own_.y1; ++y)
    for (int x = own_.x0; x < own_.x1; ++x) {
      const double* sum = &filterSum_[(size_t(y - own_.y0) * ow + (x - own_.x0)) * stride];
      const double wsum = sum[4];
      const size_t pixel = size_t(y - img.yOrigin) * img.width + (x - img.xOrigin);
      for (int k = 0; k < 4; ++k) rgba[pixel * 4 + k] = wsum != 0 ? float(sum[k] / wsum) : 0.f;
      for (int k = 0; k < aovComps_; ++k)
        aov[pixel * size_t(aovComps_) + size_t(k)] = wsum != 0 ? float(sum[5 + k] / wsum) : 0.f;
    }
}

// --- cli: buckets in a fixed order, primitives released after their last
// bucket. Workers take buckets row by row from one counter, so the
// primitives alive at any time are those of a band of rows; each primitive
// counts the buckets still to take it and is destroyed (with what its
// splits share) by the last of them. Grids are keyed by their root's
// address, which stays unique: no root is allocated during the frame.
template <typename MakeRenderer>
void RenderBucketsInOrder(const BucketLayout& layout, const std::vector<std::vector<const Primitive*>>& perBucket,
                          std::vector<std::unique_ptr<Primitive>>& prims, RenderStats& stats,
                          const MakeRenderer& makeRenderer, FrameImage& img) {
  std::vector<std::atomic<int>> pending(prims.size());
  for (const auto& list : perBucket)
    for (const Primitive* p : list) pending[size_t(p->frameIndex)].fetch_add(1, std::memory_order_relaxed);
  const int64_t buckets = int64_t(layout.own.size());
  if (stats.progress) stats.progress(0, buckets);
  std::atomic<int64_t> next{0};
  const int64_t workers = std::clamp<int64_t>(MaxThreads(), 1, std::max<int64_t>(buckets, 1));
  ParallelFor(0, workers, 1, [&](int64_t, int64_t) {
    auto br = makeRenderer();
    for (int64_t i; (i = next.fetch_add(1)) < buckets;) {
      const auto& list = perBucket[size_t(i)];
      br.Render(int(i), list, img);
      for (const Primitive* p : list) {
        const size_t k = size_t(p->frameIndex);
        if (pending[k].fetch_sub(1, std::memory_order_acq_rel) == 1) prims[k].reset();
      }
      if (stats.progress) stats.progress(1, buckets);
    }
  });
}

// ClippingPlane: true when the sample's camera-space point is on the
// negative side of a plane.
bool BucketRenderer::Clipped(float x, float y, float z) const {
  const DVec3 p = cam_.RasterToCamera(x, y, z);
  for (const ClipPlane& c : o_.clipPlanes)
    if (glm::dot(p - c.point, c.normal) < 0) return true;
  return false;
}

// Occlusion culling: true when every sample the raster bound r reaches in
// this bucket has an opaque surface nearer than the piece's nearest point
// (its fragments would all be dropped by Insert). Not with the midpoint
// depth filter, which wants the surfaces behind the nearest too.
// --- perf22: samples that no filter weighs (SetLiveRegion) need no cover;
// a piece reaching none of the others draws nothing here either (*unseen,
// not counted as hidden).
bool BucketRenderer::Occluded(const Box& b, const double r[4], bool* unseen) const {
  *unseen = false;
  // Under Hider "null" nothing is sampled and every piece is shaded for its
  // side effects (bake3d), the margin's too.
  if (!o_.occlusionCulling || !z1_.empty() || o_.hiderNull) return false;
  const int px0 = ClampedPixel(r[0], rect_.x0, rect_.x1), px1 = ClampedPixel(r[2], rect_.x0 - 1, rect_.x1 - 1);
  const int py0 = ClampedPixel(r[1], rect_.y0, rect_.y1), py1 = ClampedPixel(r[3], rect_.y0 - 1, rect_.y1 - 1);
  if (px0 > px1 || py0 > py1) return false;
  // A margin for the rounding of interpolated fragment depths.
  const float z = float(b.lo.z - 1e-5 * std::abs(b.lo.z));
  bool covered = false;
  for (int py = py0; py <= py1; ++py)
    for (int px = px0; px <= px1; ++px) {
      const int base = ((py - rect_.y0) * w_ + (px - rect_.x0)) * spp_;
      for (int s = base; s < base + spp_; ++s) {
        if (!Live(sx_[size_t(s)], sy_[size_t(s)])) continue;
        if (!(opaqueZ_[size_t(s)] < z)) return false;
        covered = true;
      }
    }
  *unseen = !covered;
  return true;
}

// The two nearest surfaces' depths of a sample, whether opaque or not (a
// surface at the depth of the nearest counts once).
void BucketRenderer::TrackSurfaces(int sample, float z) {
  float& z1 = z1_[size_t(sample)];
  float& z2 = z2_[size_t(sample)];
  if (z < z1) z2 = z1, z1 = z;
  else if (z > z1 && z < z2) z2 = z;
}

// The output variables of sample s composited as colour is: front to back,
// each fragment's value weighted by the transparency in front of it
// (shaders premultiply outputs by opacity as they do Ci).
void BucketRenderer::ResolveAov(int s) {
  float* out = &aovResolved_[size_t(s) * size_t(aovComps_)];
  float a = 0;
  for (int f : scratch_) {
    const Fragment& fr = frags_[size_t(f)];
    const float* v = &aovPool_[size_t(fr.aov)];
    if (!fr.matte)
      for (int k = 0; k < aovComps_; ++k) out[k] += (1 - a) * v[k];
    a += (1 - a) * (fr.o[0] + fr.o[1] + fr.o[2]) / 3;
    if (fr.o[0] >= 1 && fr.o[1] >= 1 && fr.o[2] >= 1) break;
  }
}

// The depth of the pixel whose samples start at base: min (the nearest
// sample), max (the farthest, FLT_MAX where a sample sees nothing),
// average (of the samples that see a surface), midpoint (the nearest of
// the samples' midpoints).
float BucketRenderer::PixelDepth(int base) const {
  float z = o_.depthFilter == DepthFilter::Max ? -FLT_MAX : FLT_MAX;
  double sum = 0;
  int hits = 0;
  for (int s = base; s < base + spp_; ++s) {
    const float d = depth_[size_t(s)];
    if (o_.depthFilter == DepthFilter::Max) z = std::max(z, d);
    else if (o_.depthFilter == DepthFilter::Average && d < FLT_MAX) sum += d, ++hits;
    else z = std::min(z, d);
  }
  if (o_.depthFilter == DepthFilter::Average) return hits ? float(sum / hits) : FLT_MAX;
  return z;
}

// Each bucket's primitives nearest first (by the near side of their bound,
// ties in RIB order), so that occlusion culling finds the opaque surfaces
// in front before what they hide.
void SortFrontToBack(const std::vector<double>& nearZ, std::vector<std::vector<const Primitive*>>& perBucket) {
  auto key = [&](const Primitive* p) { return std::make_pair(nearZ[size_t(p->frameIndex)], p->frameIndex); };
  for (auto& list : perBucket)
    std::sort(list.begin(), list.end(), [&](const Primitive* a, const Primitive* b) { return key(a) < key(b); });
}

}  // namespace

bool SameFilter(const PixelFilter& a, const PixelFilter& b) {
  return a.func == b.func && a.xWidth == b.xWidth && a.yWidth == b.yWidth;
}

const FrameImage::Layer* FrameImage::LayerOf(const PixelFilter& f) const {
  for (const Layer& l : layers)
    if (SameFilter(l.filter, f)) return &l;
  return nullptr;
}

void RenderFrame(const Options& o, const FrameShading& shading, std::vector<std::unique_ptr<Primitive>>& prims,
                 FrameImage& img, RenderStats& stats) {
  const Camera cam(o);
  img.width = cam.Width(), img.height = cam.Height();
  img.xOrigin = cam.x0, img.yOrigin = cam.y0;
  img.rgba.assign(size_t(img.width) * img.height * 4, 0.f);
  img.z.assign(size_t(img.width) * img.height, FLT_MAX);
  img.aovComps = shading.aovs.comps;
  img.aov.assign(size_t(img.width) * img.height * size_t(img.aovComps), 0.f);
  float marginX = o.filter.xWidth, marginY = o.filter.yWidth;
  for (const PixelFilter& f : OwnDisplayFilters(o)) {  // displays' and channels' own filters
    img.layers.push_back({f, std::vector<float>(img.rgba.size(), 0.f), std::vector<float>(img.aov.size(), 0.f)});
    marginX = std::max(marginX, f.xWidth), marginY = std::max(marginY, f.yWidth);
  }
  if (img.width == 0 || img.height == 0) return;
  BucketLayout layout;
  layout.bw = std::max(1, o.bucketSize[0]), layout.bh = std::max(1, o.bucketSize[1]);
  layout.nbx = (img.width + layout.bw - 1) / layout.bw, layout.nby = (img.height + layout.bh - 1) / layout.bh;
  layout.mx = int(std::ceil(marginX * 0.5f)), layout.my = int(std::ceil(marginY * 0.5f));
  layout.x0 = cam.x0, layout.y0 = cam.y0;
  layout.own.resize(size_t(layout.nbx) * layout.nby);
  layout.samples.resize(layout.own.size());
  for (int by = 0; by < layout.nby; ++by)
    for (int bx = 0; bx < layout.nbx; ++bx) {
      Rect r{cam.x0 + bx * layout.bw, cam.y0 + by * layout.bh, 0, 0};
      r.x1 = std::min(r.x0 + layout.bw, cam.x1), r.y1 = std::min(r.y0 + layout.bh, cam.y1);
      layout.own[size_t(by) * layout.nbx + bx] = r;
      layout.samples[size_t(by) * layout.nbx + bx] = Rect{r.x0 - layout.mx, r.y0 - layout.my, r.x1 + layout.mx, r.y1 + layout.my};
    }
  // Dicing rates of the primitives in front of the eye (the others get
  // theirs piece by piece as eye splits bring them in front).
  // Bounds over the motion and displacement, once per primitive (motion
  // bounds clone a shape per key): the buckets below use them too.
  std::vector<Box> bounds(prims.size());
  ParallelFor(0, int64_t(prims.size()), 64, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      Primitive& p = *prims[size_t(i)];
      p.frameIndex = int(i);
      const Box b = bounds[size_t(i)] = DisplacedBound(p);
      if (b.Empty() || !IsFinite(b.lo) || !IsFinite(b.hi)) continue;
      p.shadingRateScale = BlurShadingRateScale(o, cam, p, b);  // before any dicing rate is fixed
    }
  });
  UnifyRateGroupScales(prims);
  ParallelFor(0, int64_t(prims.size()), 64, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      Primitive& p = *prims[size_t(i)];
      const Box& b = bounds[size_t(i)];
      double r[4];
      if (b.Empty() || !IsFinite(b.lo) || !IsFinite(b.hi)) continue;
      if (RasterBound(cam, b, r)) (void)p.SetDiceRate(cam, MicroSide(p), o.gridSize);
    }
  });
  std::vector<std::vector<const Primitive*>> perBucket(layout.own.size());
  std::vector<double> nearZ(prims.size());
  std::vector<std::shared_ptr<SplitNode>> roots(prims.size());
  for (const auto& p : prims) {
    const Box& b = bounds[size_t(p->frameIndex)];
    nearZ[size_t(p->frameIndex)] = b.lo.z;
    if (!IsFinite(b.lo) || !IsFinite(b.hi)) {
      ++stats.degenerate;  // NaN or infinite points
      continue;
    }
    if (b.Empty() || b.hi.z < cam.hither || b.lo.z > cam.yon) continue;
    double r[4] = {-1e300, -1e300, 1e300, 1e300};
    if (!BlurredRasterBound(o, cam, b, r)) r[0] = r[1] = -1e300, r[2] = r[3] = 1e300;
    int bx0, bx1, by0, by1;
    layout.Range(r, &bx0, &bx1, &by0, &by1);
    std::vector<int> buckets;
    for (int by = by0; by <= by1; ++by)
      for (int bx = bx0; bx <= bx1; ++bx) {
        const size_t i = size_t(by) * layout.nbx + bx;
        if (layout.samples[i].Overlaps(r[0], r[1], r[2], r[3])) perBucket[i].push_back(p.get()), buckets.push_back(int(i));
      }
    roots[size_t(p->frameIndex)] = SplitTree::Root(*p, b, std::move(buckets));
  }
  SortFrontToBack(nearZ, perBucket);
  GridCache cache;
  const SplitTree tree(o, cam, layout, stats);
  RenderBucketsInOrder(
      layout, perBucket, prims, stats,
      [&] { return BucketRenderer(o, cam, shading, layout, tree, roots, cache, stats); }, img);
}

}  // namespace shl::reyes
