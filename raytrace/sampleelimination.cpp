#include "raytrace/sampleelimination.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <utility>

#include "util/morton.h"
#include "util/parallel.h"

namespace shl {

namespace {

constexpr uint32_t kGone = std::numeric_limits<uint32_t>::max();
constexpr uint32_t kCellsPerAxis = 1u << 21;  // what a 63-bit Morton key holds

// The candidates sorted into cubic cells of twice the neighbourhood's radius,
// so the neighbours of a point lie in the 8 cells nearest to it.
// Occupied cells only, in an open-addressing table keyed by the Morton code
// of the cell's coordinates (a surface fills few cells of its bounding box).
class CellGrid {
 public:
  CellGrid(const Vec3& lo, float cellSize) : lo_(lo), inverse_(1.0f / cellSize) {}

  glm::uvec3 Cell(const Vec3& p) const {
    const Vec3 c = glm::clamp((p - lo_) * inverse_, Vec3(0.0f), Vec3(float(kCellsPerAxis - 1)));
    return glm::uvec3(c);
  }
  static uint64_t Key(const glm::uvec3& c) { return morton::Encode(c.x, c.y, c.z); }
  bool SameCell(const Vec3& a, const Vec3& b) const { return Cell(a) == Cell(b); }

  // keyOf(i) is the key of candidate i, in increasing order of i.
  template <typename KeyOf>
  void Build(size_t count, KeyOf&& keyOf) {
    size_t cells = 0;
    for (size_t i = 0; i < count; ++i) cells += i == 0 || keyOf(i) != keyOf(i - 1);
    size_t capacity = 16;
    while (capacity < 2 * cells) capacity *= 2;
    slots_.assign(capacity, Slot{});
    mask_ = capacity - 1;
    shift_ = 64 - std::countr_zero(uint64_t(capacity));
    for (size_t begin = 0; begin < count;) {
      size_t end = begin + 1;
      while (end < count && keyOf(end) == keyOf(begin)) ++end;
      Slot* s = &slots_[Hash(keyOf(begin))];
      while (s->key != kEmpty) s = &slots_[(size_t(s - slots_.data()) + 1) & mask_];
      *s = {keyOf(begin), uint32_t(begin), uint32_t(end)};
      begin = end;
    }
  }

  // Calls visit(j) for every candidate j in the 2 x 2 x 2 cells that hold
  // the cube of half a cell's side around p (fewer table lookups, which
  // miss the cache, than 27 cells of the neighbourhood's size).
  template <typename Visit>
  void ForNear(const Vec3& p, Visit&& visit) const {
    const glm::ivec3 base(glm::floor((p - lo_) * inverse_ - 0.5f));
    for (int dz = 0; dz <= 1; ++dz)
      for (int dy = 0; dy <= 1; ++dy)
        for (int dx = 0; dx <= 1; ++dx) {
          const glm::ivec3 n = base + glm::ivec3(dx, dy, dz);
          if (glm::any(glm::lessThan(n, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(n, glm::ivec3(kCellsPerAxis))))
            continue;
          const uint64_t key = Key(glm::uvec3(n));
          for (size_t h = Hash(key);; h = (h + 1) & mask_) {
            const Slot& s = slots_[h];
            if (s.key == kEmpty) break;
            if (s.key != key) continue;
            for (uint32_t j = s.begin; j < s.end; ++j) visit(j);
            break;
          }
        }
  }

 private:
  static constexpr uint64_t kEmpty = std::numeric_limits<uint64_t>::max();
  struct Slot {
    uint64_t key = kEmpty;
    uint32_t begin = 0, end = 0;
  };
    // SplitMix64's finalizer: Morton keys of a surface share most of their
  // bits, which a bare multiplicative hash clusters into long probe runs.
  size_t Hash(uint64_t key) const {
    key ^= key >> 30;
    key *= 0xBF58476D1CE4E5B9ull;
    key ^= key >> 27;
    key *= 0x94D049BB133111EBull;
    key ^= key >> 31;
    return size_t(key >> shift_);
  }

  Vec3 lo_;
  float inverse_;
  std::vector<Slot> slots_;
  size_t mask_ = 0;
  int shift_ = 63;
};

// Reorders samples so that new position k holds old sample order[k].second,
// in place (following each cycle of the permutation once).
void Permute(std::vector<SurfaceSample>& samples, std::vector<std::pair<uint64_t, uint32_t>>& order) {
  for (uint32_t k = 0; k < order.size(); ++k) {
    if (order[k].second == k) continue;
    const SurfaceSample first = samples[k];
    for (uint32_t at = k;;) {
      const uint32_t from = order[at].second;
      order[at].second = at;
      if (from == k) {
        samples[at] = first;
        break;
      }
      samples[at] = samples[from];
      at = from;
    }
  }
}

// The candidates of one tile by weight: a 4-ary max-heap (ties: lower
// index on top, so the order of removal is fully determined). Weights live
// in the entries and four children share a cache line; a tile's heap fits
// in cache, which one heap over every candidate did not (sinking lowered
// weights was most of the time, in cache misses).
class TileHeap {
 public:
  // slot[i] is where candidate i sits in this heap, for i in the tile.
  explicit TileHeap(std::vector<uint32_t>& slot) : slot_(slot) {}

  // The candidates in [begin, end) that are still in, with their weights.
  void Fill(uint32_t begin, uint32_t end, const std::vector<float>& weights) {
    heap_.clear();
    for (uint32_t i = begin; i < end; ++i)
      if (slot_[i] != kGone) slot_[i] = uint32_t(heap_.size()), heap_.push_back({weights[i], i});
    for (size_t k = heap_.size() / kArity + 1; k-- > 0;) Sink(k);
  }
  size_t size() const { return heap_.size(); }
  uint32_t Pop() {
    const uint32_t top = heap_[0].index;
    slot_[top] = kGone;
    heap_[0] = heap_.back();
    heap_.pop_back();
    if (!heap_.empty()) {
      slot_[heap_[0].index] = 0;
      Sink(0);
    }
    return top;
  }
  // Candidate i (in the tile, still in) lost `by` of its weight.
  void Lower(uint32_t i, float by) {
    const uint32_t k = slot_[i];
    heap_[k].weight -= by;
    Sink(k);
  }

 private:
  static constexpr size_t kArity = 4;
  struct Entry {
    float weight;
    uint32_t index;
    bool Above(const Entry& o) const { return weight > o.weight || (weight == o.weight && index < o.index); }
  };
  void Sink(size_t k) {
    if (k >= heap_.size()) return;
    const Entry item = heap_[k];
    for (;;) {
      const size_t first = kArity * k + 1;
      if (first >= heap_.size()) break;
      size_t best = first;
      const size_t last = std::min(first + kArity, heap_.size());
      for (size_t c = first + 1; c < last; ++c)
        if (heap_[c].Above(heap_[best])) best = c;
      if (!heap_[best].Above(item)) break;
      heap_[k] = heap_[best];
      slot_[heap_[k].index] = uint32_t(k);
      k = best;
    }
    heap_[k] = item;
    slot_[item.index] = uint32_t(k);
  }

  std::vector<Entry> heap_;
  std::vector<uint32_t>& slot_;
};

}  // namespace

Status EliminateSamples(std::vector<SurfaceSample>& samples, uint64_t keep, double area) {
  const uint64_t count = samples.size();
  if (keep >= count) return {};
  if (count >= kGone) return MakeError("too many candidates for sample elimination (" + std::to_string(count) + ")");
  if (!(area > 0) || !std::isfinite(area)) return MakeError("sample elimination needs a positive surface area");

  // Yuksel's parameters for two-dimensional domains: rMax is the radius of
  // `keep` disks packed hexagonally on the area; pairs closer than 2 rMin
  // all weigh the same, which keeps the elimination from favouring the
  // chance gaps of the candidates (weight limiting, gamma 1.5, beta 0.65).
  const double rMax = std::sqrt(area / (2 * std::sqrt(3.0) * double(keep)));
  const double rMin = rMax * (1 - std::pow(double(keep) / double(count), 1.5)) * 0.65;
  const float reach = float(2 * rMax), floorDistance = float(2 * rMin);
  auto weight = [&](const SurfaceSample& a, const SurfaceSample& b) {
    const Vec3 d = a.position - b.position;
    const float d2 = glm::dot(d, d);
    if (!(d2 < reach * reach) || glm::dot(a.normal, b.normal) < 0.5f) return 0.0f;
    const float w = 1 - std::max(std::sqrt(d2), floorDistance) / reach;
    const float w2 = w * w, w4 = w2 * w2;
    return w4 * w4;  // alpha = 8
  };

  Vec3 lo = samples[0].position, hi = lo;
  for (const SurfaceSample& s : samples) lo = glm::min(lo, s.position), hi = glm::max(hi, s.position);
  const float extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  // Cells at least twice the neighbourhood's radius, and few enough per axis for the key.
  CellGrid grid(lo, std::max({2 * reach, extent / float(kCellsPerAxis - 2), std::numeric_limits<float>::min()}));
  {
    std::vector<std::pair<uint64_t, uint32_t>> order(count);
    ParallelFor(0, int64_t(count), 16384, [&](int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) order[i] = {CellGrid::Key(grid.Cell(samples[i].position)), uint32_t(i)};
    });
    std::sort(order.begin(), order.end());
    grid.Build(count, [&](size_t i) { return order[i].first; });
    Permute(samples, order);
  }

  std::vector<float> weights(count);
  ParallelFor(0, int64_t(count), 4096, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      float sum = 0;
      grid.ForNear(samples[i].position, [&](uint32_t j) {
        if (j != uint32_t(i)) sum += weight(samples[i], samples[j]);
      });
      weights[i] = sum;
    }
  });

  // Eliminate tile by tile: runs of whole cells along the Morton curve, each
  // keeping its share of `keep` (a running rounding, so the total is exact).
  // A removal lowers its neighbours' weights in later tiles too, so a tile
  // starts from what its finished neighbours left. Sequential, so the result
  // does not depend on the threads.
  constexpr uint32_t kTileCandidates = 1u << 14;
  std::vector<uint32_t> slot(count, 0);  // kGone once removed
  TileHeap heap(slot);
  uint64_t keptBefore = 0;
  for (uint32_t begin = 0; begin < count;) {
    uint32_t end = std::min<uint64_t>(count, uint64_t(begin) + kTileCandidates);
    while (end < count && grid.SameCell(samples[end - 1].position, samples[end].position)) ++end;
    const uint64_t keptAfter = (uint64_t(end) * keep + count / 2) / count;
    heap.Fill(begin, end, weights);
    while (heap.size() > keptAfter - keptBefore) {
      const uint32_t gone = heap.Pop();
      grid.ForNear(samples[gone].position, [&](uint32_t j) {
        if (slot[j] == kGone) return;
        const float w = weight(samples[gone], samples[j]);
        if (w == 0) return;
        if (j >= begin && j < end) heap.Lower(j, w);
        else weights[j] -= w;
      });
    }
    keptBefore = keptAfter;
    begin = end;
  }
  size_t kept = 0;
  for (uint32_t i = 0; i < count; ++i)
    if (slot[i] != kGone) samples[kept++] = samples[i];
  samples.resize(kept);
  samples.shrink_to_fit();
  return {};
}

}  // namespace shl
