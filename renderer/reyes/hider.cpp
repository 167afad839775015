#include "renderer/reyes/hider.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <mutex>
#include <set>

#include "renderer/reyes/displacement.h"
#include "renderer/reyes/gridcache.h"
#include "renderer/reyes/stats.h"
#include "util/parallel.h"
#include "util/random.h"

namespace shl::reyes {
namespace {

// One surface sample behind a sample position: depth, colour and opacity.
struct Fragment {
  float z;
  float c[3], o[3];
  int next;  // the sample's next fragment (-1 ends), in insertion order reversed
  bool matte;  // Matte 1: hides what is behind, adds neither colour nor alpha
};

struct Rect {
  int x0, y0, x1, y1;  // [x0, x1) x [y0, y1)
  bool Overlaps(double bx0, double by0, double bx1, double by1) const {
    return bx1 >= x0 && bx0 < x1 && by1 >= y0 && by0 < y1;
  }
};

// Seed of the sample pattern of pixel (x, y): the same in every bucket and thread.
uint64_t PixelSeed(int x, int y) {
  return (uint64_t(uint32_t(x)) * 0x9e3779b97f4a7c15ull) ^ (uint64_t(uint32_t(y)) * 0xc2b2ae3d27d4eb4full) ^
         0x5bd1e995ull;
}

// Perspective points nearer than this are not projected: pieces reaching
// it are eye-split.
constexpr double kEyePlane = 1e-6;

// Where eye splits cut: a little beyond kEyePlane, so that the part in
// front has a raster bound despite rounding (and the part behind holds only
// what hither clips or what lies within 1e-5 of the eye).
double EyeSplitDepth(const Camera& cam) { return std::max(cam.hither, 10 * kEyePlane); }

// Raster bound of a camera-space box; false when it reaches the eye plane.
bool RasterBound(const Camera& cam, const Box& b, double r[4]) {
  if (cam.perspective && b.lo.z <= kEyePlane) return false;
  r[0] = r[1] = 1e300, r[2] = r[3] = -1e300;
  for (int k = 0; k < 8; ++k) {
    const DVec3 p((k & 1) ? b.hi.x : b.lo.x, (k & 2) ? b.hi.y : b.lo.y, (k & 4) ? b.hi.z : b.lo.z);
    const DVec3 q = cam.ToRaster(p);
    r[0] = std::min(r[0], q.x), r[1] = std::min(r[1], q.y);
    r[2] = std::max(r[2], q.x), r[3] = std::max(r[3], q.y);
  }
  return true;
}

// True when the camera-space box lies wholly outside one side of the view
// pyramid through raster rectangle r (perspective). Works for boxes that
// reach behind the eye, which have no raster bound: only their part in
// front (z >= 0) is tested, as the side planes extended behind the eye
// bound the mirrored pyramid there.
bool OutsidePyramid(const Camera& cam, const Rect& r, Box b) {
  if (b.hi.z < 0) return true;
  b.lo.z = std::max(b.lo.z, 0.0);
  const double* s = cam.screen;
  const double left = s[0] + (s[1] - s[0]) * r.x0 / cam.xRes, right = s[0] + (s[1] - s[0]) * r.x1 / cam.xRes;
  const double top = s[3] - (s[3] - s[2]) * r.y0 / cam.yRes, bottom = s[3] - (s[3] - s[2]) * r.y1 / cam.yRes;
  // Each plane as (a, c) of a * coordinate + c * z >= 0 inside, on x or y.
  struct Plane {
    int axis;
    double a, c;
  } planes[4] = {{0, cam.focal, -left}, {0, -cam.focal, right}, {1, cam.focal, -bottom}, {1, -cam.focal, top}};
  for (const Plane& pl : planes) {
    bool allOutside = true;
    for (int k = 0; k < 8 && allOutside; ++k) {
      const double x = (k & 1) ? b.hi.x : b.lo.x, y = (k & 2) ? b.hi.y : b.lo.y, z = (k & 4) ? b.hi.z : b.lo.z;
      if (pl.a * (pl.axis == 0 ? x : y) + pl.c * z >= 0) allOutside = false;
    }
    if (allOutside) return true;
  }
  return false;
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

// Whether sample (x, y) is in triangle (a, b, c), with its barycentric
// weights. Samples on an edge belong to the triangle whose inside lies to
// the edge's +x side (or +y for horizontal edges): a top-left rule, so a
// sample on an edge shared by two micropolygons is counted once.
bool FillWeights(RasterPoint a, RasterPoint b, RasterPoint c, float x, float y, float* la, float* lb, float* lc) {
  const RasterPoint tri[3] = {a, b, c};
  float w[3];
  for (int k = 0; k < 3; ++k) {
    const RasterPoint p = tri[(k + 1) % 3], q = tri[(k + 2) % 3], r = tri[k];
    bool flip, flipR;
    const float e = EdgeValue(p, q, x, y, &flip), er = EdgeValue(p, q, r.x, r.y, &flipR);
    if (er == 0) return false;  // degenerate
    if (e == 0) {
      // The edge's normal towards r: (-(dy), dx) of the lesser-first edge, times er's sign.
      const RasterPoint lo = q < p ? q : p, hi = q < p ? p : q;
      const float nx = -(hi.y - lo.y) * (er > 0 ? 1 : -1), ny = (hi.x - lo.x) * (er > 0 ? 1 : -1);
      if (!(nx > 0 || (nx == 0 && ny > 0))) return false;
    } else if ((e > 0) != (er > 0)) {
      return false;
    }
    w[k] = e / er;
  }
  *la = w[0], *lb = w[1], *lc = w[2];
  return true;
}

double MicroSide(const Primitive& p) { return std::sqrt(std::max(p.attributes->shadingRate, 1e-4f)); }

void ReportShadingError(const std::string& message) {
  static std::mutex mutex;
  static std::set<std::string> seen;
  std::lock_guard<std::mutex> lock(mutex);
  if (seen.insert(message).second) Report(Severity::Error, {}, message + " (grids of this shader are skipped)");
}

// The frame's buckets: their pixels, and the pixels whose samples they
// compute (the filter's margin beyond their edges).
struct BucketLayout {
  int bw = 16, bh = 16, nbx = 0, nby = 0, mx = 0, my = 0, x0 = 0, y0 = 0;
  std::vector<Rect> own, samples;
  // Buckets [*bx0, *bx1] x [*by0, *by1] may overlap raster bound r.
  void Range(const double r[4], int* bx0, int* bx1, int* by0, int* by1) const {
    auto range = [](double lo, double hi, int origin, int size, int margin, int count, int* a, int* b) {
      *a = int(std::clamp(std::floor((lo - origin - margin) / size) - 1, 0.0, double(count - 1)));
      *b = int(std::clamp(std::floor((hi - origin + margin) / size) + 1, 0.0, double(count - 1)));
    };
    range(r[0], r[2], x0, bw, mx, nbx, bx0, bx1);
    range(r[1], r[3], y0, bh, my, nby, by0, by1);
  }
  int Overlapping(const double r[4]) const {
    int bx0, bx1, by0, by1, n = 0;
    Range(r, &bx0, &bx1, &by0, &by1);
    for (int by = by0; by <= by1; ++by)
      for (int bx = bx0; bx <= bx1; ++bx) n += samples[size_t(by) * nbx + bx].Overlaps(r[0], r[1], r[2], r[3]);
    return n;
  }
};

class BucketRenderer {
 public:
  BucketRenderer(const Options& o, const Camera& cam, const FrameShading& shading, const BucketLayout& layout,
                 GridCache& cache, RenderStats& stats)
      : o_(o), cam_(cam), shading_(shading), layout_(layout), cache_(cache), stats_(stats),
        spp_(o.xSamples * o.ySamples) {}

  void Render(const Rect& own, const Rect& samples, const std::vector<const Primitive*>& prims, FrameImage& img);

 private:
  void SetupSamples();
  void Process(const Primitive& prim);
  void SampleGrid(const Grid& g);
  void Insert(int sample, float z, const float* c, const float* op, bool matte);
  void Resolve();
  void Filter(FrameImage& img);

  const Options& o_;
  const Camera& cam_;
  const FrameShading& shading_;
  const BucketLayout& layout_;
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
  std::vector<float> rx_, ry_;
  std::vector<int> scratch_;
};

void BucketRenderer::SetupSamples() {
  const size_t n = size_t(w_) * h_ * spp_;
  sx_.resize(n), sy_.resize(n);
  for (int y = rect_.y0; y < rect_.y1; ++y)
    for (int x = rect_.x0; x < rect_.x1; ++x) {
      SplitMix64 rng{PixelSeed(x, y)};
      const size_t base = (size_t(y - rect_.y0) * w_ + (x - rect_.x0)) * spp_;
      for (int k = 0; k < spp_; ++k) {
        const int a = k % o_.xSamples, b = k / o_.xSamples;
        const float jx = rng.UniformFloat(), jy = rng.UniformFloat();
        sx_[base + k] = float(x) + (a + 0.5f + o_.jitter * (jx - 0.5f)) / o_.xSamples;
        sy_[base + k] = float(y) + (b + 0.5f + o_.jitter * (jy - 0.5f)) / o_.ySamples;
      }
    }
  opaqueZ_.assign(n, FLT_MAX);
  head_.assign(n, -1);
  frags_.clear();
}

void BucketRenderer::Render(const Rect& own, const Rect& samples, const std::vector<const Primitive*>& prims,
                            FrameImage& img) {
  own_ = own, rect_ = samples;
  w_ = rect_.x1 - rect_.x0, h_ = rect_.y1 - rect_.y0;
  SetupSamples();
  stats_.samples += int64_t(sx_.size());
  {
    PhaseTimer timer(stats_.processNs);
    for (const Primitive* p : prims) Process(*p);
  }
  stats_.fragments += int64_t(frags_.size());
  PhaseTimer timer(stats_.filterNs);
  Resolve();
  Filter(img);
}

void BucketRenderer::Process(const Primitive& root) {
  // Depth-first over the split tree; pieces outside this bucket are dropped.
  // Each piece carries its path from the root (a leading 1, then one bit
  // per split) to name its grid in the cache.
  struct Piece {
    std::unique_ptr<Primitive> prim;
    uint64_t path;
  };
  std::vector<Piece> stack;
  std::vector<std::unique_ptr<Primitive>> children;
  const Primitive* current = &root;
  std::unique_ptr<Primitive> owned;
  uint64_t path = 1;
  auto pushChildren = [&](int eyeSplits) {
    for (size_t c = 0; c < children.size(); ++c) {
      children[c]->eyeSplits = eyeSplits;
      // Past 63 levels paths stop being unique: such grids are not shared.
      stack.push_back({std::move(children[c]), path >> 62 ? 0 : (path << 1) | c});
    }
    ++stats_.splits;
  };
  for (;;) {
    const Primitive& p = *current;
    const Box b = DisplacedBound(p);
    double r[4];
    bool keep = !(b.hi.z < cam_.hither || b.lo.z > cam_.yon);
    if (keep && cam_.perspective && b.lo.z <= kEyePlane && OutsidePyramid(cam_, rect_, b)) {
      ++stats_.culled;
      keep = false;
    } else if (keep && !RasterBound(cam_, b, r)) {
      // Crosses the eye plane: split until the pieces are in front or behind.
      keep = false;
      if (p.eyeSplits >= o_.eyeSplits) {
        ++stats_.eyeSplitDrops;
      } else {
        // Cut at the depth, then in half, in turn: the depth cut keeps whole
        // what is in front (a floor around the eye), halving shrinks what
        // still straddles (a curved piece's bulge, a sliver at the cut).
        children.clear();
        if (p.eyeSplits % 2 == 0) {
          p.SplitAtDepth(cam_, EyeSplitDepth(cam_), children);
        } else {
          double lu, lv;
          p.Extents(cam_, false, &lu, &lv);
          p.Split(lu >= lv, children);
        }
        pushChildren(p.eyeSplits + 1);
      }
    } else if (keep && !rect_.Overlaps(r[0], r[1], r[2], r[3])) {
      ++stats_.culled;
      keep = false;
    }
    // Roots had their chance in RenderFrame; pieces of splits are ours to fix.
    if (keep && !p.HasDiceRate() && !(current == owned.get() && owned->SetDiceRate(cam_, MicroSide(p), o_.gridSize))) {
      double lu, lv;
      p.Extents(cam_, true, &lu, &lv);
      children.clear();
      p.Split(lu >= lv, children);
      pushChildren(p.eyeSplits);
      keep = false;
    }
    int nu = 0, nv = 0;
    bool splitU = false;
    if (keep && !p.DiceSize(o_.gridSize, &nu, &nv, &splitU)) {
      children.clear();
      p.Split(splitU, children);
      pushChildren(p.eyeSplits);
    } else if (keep) {
      auto make = [&]() -> std::shared_ptr<const Grid> {
        auto grid = std::make_shared<Grid>();
        {
          PhaseTimer timer(stats_.diceNs);
          p.Dice(nu + 1, nv + 1, cam_, *grid);
        }
        const DVec3 pad = DisplacementPad(*p.attributes, p.cameraFromObject);
        for (int k = 0; k < 3; ++k) grid->displacementPad[k] = float(pad[k]);
        grid->randomSeed = SplitMix64{SplitMix64{uint64_t(root.frameIndex)}.Next() ^ path}.Next();
        ++stats_.grids;
        stats_.micropolygons += int64_t(nu) * nv;
        PhaseTimer timer(stats_.shadeNs);
        Status s = ShadeGrid(*grid, shading_);
        if (s.ok()) return grid;
        ++stats_.shadingErrors;
        ReportShadingError(s.message());
        return nullptr;
      };
      const int users = path ? layout_.Overlapping(r) : 1;
      if (auto grid = cache_.Get({&root, path}, users, make)) {
        PhaseTimer timer(stats_.sampleNs);
        SampleGrid(*grid);
      }
    }
    if (stack.empty()) break;
    owned = std::move(stack.back().prim);
    path = stack.back().path;
    stack.pop_back();
    current = owned.get();
  }
}

void BucketRenderer::Insert(int sample, float z, const float* c, const float* op, bool matte) {
  if (z < cam_.hither || z > cam_.yon || z >= opaqueZ_[size_t(sample)]) return;
  Fragment f;
  f.z = z;
  for (int k = 0; k < 3; ++k) f.c[k] = c[k], f.o[k] = op[k];
  f.next = head_[size_t(sample)];
  f.matte = matte;
  head_[size_t(sample)] = int(frags_.size());
  frags_.push_back(f);
  if (op[0] >= 1 && op[1] >= 1 && op[2] >= 1) opaqueZ_[size_t(sample)] = z;
}

void BucketRenderer::SampleGrid(const Grid& g) {
  const int n = g.Size();
  rx_.resize(size_t(n)), ry_.resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    const DVec3 q = cam_.ToRaster(DVec3(g.P[size_t(i) * 3], g.P[size_t(i) * 3 + 1], g.P[size_t(i) * 3 + 2]));
    rx_[size_t(i)] = float(q.x), ry_[size_t(i)] = float(q.y);
  }
  const bool oneSided = g.attributes->sides == 1;
  const bool smooth = g.attributes->smoothShading;
  const bool matte = g.attributes->matte;
  auto facingAway = [&](int i) {
    const float* ng = &g.Ng[size_t(i) * 3];
    const float* in = &g.I[size_t(i) * 3];
    return ng[0] * in[0] + ng[1] * in[1] + ng[2] * in[2] > 0;
  };
  auto Pt = [&](int i) { return RasterPoint{rx_[size_t(i)], ry_[size_t(i)]}; };
  for (int j = 0; j + 1 < g.nv; ++j)
    for (int i = 0; i + 1 < g.nu; ++i) {
      // Corners counter-clockwise in (u, v): a (i,j), b (i+1,j), c (i+1,j+1), d (i,j+1).
      const int v[4] = {j * g.nu + i, j * g.nu + i + 1, (j + 1) * g.nu + i + 1, (j + 1) * g.nu + i};
      if (oneSided && facingAway(v[0]) && facingAway(v[1]) && facingAway(v[2]) && facingAway(v[3])) continue;
      float minX = rx_[size_t(v[0])], maxX = minX, minY = ry_[size_t(v[0])], maxY = minY;
      for (int k = 1; k < 4; ++k) {
        minX = std::min(minX, rx_[size_t(v[k])]), maxX = std::max(maxX, rx_[size_t(v[k])]);
        minY = std::min(minY, ry_[size_t(v[k])]), maxY = std::max(maxY, ry_[size_t(v[k])]);
      }
      if (!(maxX >= rect_.x0 && minX < rect_.x1 && maxY >= rect_.y0 && minY < rect_.y1)) continue;
      const int px0 = std::max(rect_.x0, int(std::floor(minX))), px1 = std::min(rect_.x1 - 1, int(std::floor(maxX)));
      const int py0 = std::max(rect_.y0, int(std::floor(minY))), py1 = std::min(rect_.y1 - 1, int(std::floor(maxY)));
      // Constant shading: one colour per micropolygon, the mean of its corners.
      float flatC[3] = {0, 0, 0}, flatO[3] = {0, 0, 0};
      if (!smooth)
        for (int k = 0; k < 4; ++k)
          for (int c = 0; c < 3; ++c) {
            flatC[c] += 0.25f * g.Ci[size_t(v[k]) * 3 + c];
            flatO[c] += 0.25f * g.Oi[size_t(v[k]) * 3 + c];
          }
      for (int py = py0; py <= py1; ++py)
        for (int px = px0; px <= px1; ++px) {
          const int base = ((py - rect_.y0) * w_ + (px - rect_.x0)) * spp_;
          for (int s = base; s < base + spp_; ++s) {
            const float x = sx_[size_t(s)], y = sy_[size_t(s)];
            // The quad as triangles (a,b,c) and (a,c,d), each sample in at
            // most one of them and of the grid's micropolygons (FillWeights).
            for (int tri = 0; tri < 2; ++tri) {
              const int ia = v[0], ib = v[tri ? 2 : 1], ic = v[tri ? 3 : 2];
              float l0, l1, l2;
              if (!FillWeights(Pt(ia), Pt(ib), Pt(ic), x, y, &l0, &l1, &l2)) continue;
              const float z = l0 * g.P[size_t(ia) * 3 + 2] + l1 * g.P[size_t(ib) * 3 + 2] + l2 * g.P[size_t(ic) * 3 + 2];
              if (smooth) {
                float c[3], op[3];
                for (int k = 0; k < 3; ++k) {
                  c[k] = l0 * g.Ci[size_t(ia) * 3 + k] + l1 * g.Ci[size_t(ib) * 3 + k] + l2 * g.Ci[size_t(ic) * 3 + k];
                  op[k] = l0 * g.Oi[size_t(ia) * 3 + k] + l1 * g.Oi[size_t(ib) * 3 + k] + l2 * g.Oi[size_t(ic) * 3 + k];
                }
                Insert(s, z, c, op, matte);
              } else {
                Insert(s, z, flatC, flatO, matte);
              }
              break;
            }
          }
        }
    }
}

void BucketRenderer::Resolve() {
  const size_t n = sx_.size();
  color_.assign(n * 3, 0.f), alpha_.assign(n, 0.f), depth_.assign(n, FLT_MAX);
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
  }
}

void BucketRenderer::Filter(FrameImage& img) {
  const PixelFilter& f = o_.filter;
  const int mx = int(std::ceil(f.xWidth * 0.5f)), my = int(std::ceil(f.yWidth * 0.5f));
  for (int y = own_.y0; y < own_.y1; ++y)
    for (int x = own_.x0; x < own_.x1; ++x) {
      double sum[4] = {0, 0, 0, 0}, wsum = 0;
      const float cx = x + 0.5f, cy = y + 0.5f;
      for (int py = std::max(rect_.y0, y - my); py <= std::min(rect_.y1 - 1, y + my); ++py)
        for (int px = std::max(rect_.x0, x - mx); px <= std::min(rect_.x1 - 1, x + mx); ++px) {
          const int base = ((py - rect_.y0) * w_ + (px - rect_.x0)) * spp_;
          for (int s = base; s < base + spp_; ++s) {
            const float w = f(sx_[size_t(s)] - cx, sy_[size_t(s)] - cy);
            if (w == 0) continue;
            for (int k = 0; k < 3; ++k) sum[k] += double(w) * color_[size_t(s) * 3 + k];
            sum[3] += double(w) * alpha_[size_t(s)];
            wsum += w;
          }
        }
      float* out = &img.rgba[(size_t(y - img.yOrigin) * img.width + (x - img.xOrigin)) * 4];
      for (int k = 0; k < 4; ++k) out[k] = wsum != 0 ? float(sum[k] / wsum) : 0.f;
      // Depth: the nearest of the pixel's own samples (depthfilter "min").
      float z = FLT_MAX;
      const int base = ((y - rect_.y0) * w_ + (x - rect_.x0)) * spp_;
      for (int s = base; s < base + spp_; ++s) z = std::min(z, depth_[size_t(s)]);
      img.z[size_t(y - img.yOrigin) * img.width + (x - img.xOrigin)] = z;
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
      br.Render(layout.own[size_t(i)], layout.samples[size_t(i)], list, img);
      for (const Primitive* p : list) {
        const size_t k = size_t(p->frameIndex);
        if (pending[k].fetch_sub(1, std::memory_order_acq_rel) == 1) prims[k].reset();
      }
      if (stats.progress) stats.progress(1, buckets);
    }
  });
}

}  // namespace

void RenderFrame(const Options& o, const FrameShading& shading, std::vector<std::unique_ptr<Primitive>>& prims,
                 FrameImage& img, RenderStats& stats) {
  const Camera cam(o);
  img.width = cam.Width(), img.height = cam.Height();
  img.xOrigin = cam.x0, img.yOrigin = cam.y0;
  img.rgba.assign(size_t(img.width) * img.height * 4, 0.f);
  img.z.assign(size_t(img.width) * img.height, FLT_MAX);
  if (img.width == 0 || img.height == 0) return;
  BucketLayout layout;
  layout.bw = std::max(1, o.bucketSize[0]), layout.bh = std::max(1, o.bucketSize[1]);
  layout.nbx = (img.width + layout.bw - 1) / layout.bw, layout.nby = (img.height + layout.bh - 1) / layout.bh;
  layout.mx = int(std::ceil(o.filter.xWidth * 0.5f)), layout.my = int(std::ceil(o.filter.yWidth * 0.5f));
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
  ParallelFor(0, int64_t(prims.size()), 64, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      Primitive& p = *prims[size_t(i)];
      p.frameIndex = int(i);
      const Box b = DisplacedBound(p);
      double r[4];
      if (!b.Empty() && IsFinite(b.lo) && IsFinite(b.hi) && RasterBound(cam, b, r))
        (void)p.SetDiceRate(cam, MicroSide(p), o.gridSize);
    }
  });
  std::vector<std::vector<const Primitive*>> perBucket(layout.own.size());
  for (const auto& p : prims) {
    const Box b = DisplacedBound(*p);
    if (!IsFinite(b.lo) || !IsFinite(b.hi)) {
      ++stats.degenerate;  // NaN or infinite points
      continue;
    }
    if (b.Empty() || b.hi.z < cam.hither || b.lo.z > cam.yon) continue;
    double r[4] = {-1e300, -1e300, 1e300, 1e300};
    RasterBound(cam, b, r);
    int bx0, bx1, by0, by1;
    layout.Range(r, &bx0, &bx1, &by0, &by1);
    for (int by = by0; by <= by1; ++by)
      for (int bx = bx0; bx <= bx1; ++bx) {
        const size_t i = size_t(by) * layout.nbx + bx;
        if (layout.samples[i].Overlaps(r[0], r[1], r[2], r[3])) perBucket[i].push_back(p.get());
      }
  }
  GridCache cache;
  RenderBucketsInOrder(layout, perBucket, prims, stats, [&] { return BucketRenderer(o, cam, shading, layout, cache, stats); },
                       img);
}

}  // namespace shl::reyes
