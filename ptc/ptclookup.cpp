#include "ptc/ptclookup.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <vector>

namespace shl {

namespace {
// nanoflann's dataset adaptor over the cloud's positions.
struct Positions {
  const std::vector<Vec3>* p;
  size_t kdtree_get_point_count() const { return p->size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return (*p)[i][int(dim)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Positions>, Positions, 3,
                                                   uint32_t>;

float Length2(const Vec3& v) { return glm::dot(v, v); }
}  // namespace

// One class of radius: its points in a uniform grid of cells as wide as
// the class's largest radius, for the searches that reach a few cells (a
// lookup with a small filter radius reaches its class's radius: 2 to 3
// cells a side; on a million-point bake it finds ~3 points, where
// descending seven k-d trees cost 3 us a lookup), and in a k-d tree, built
// at the first search that reaches farther or finds nothing (nearest point).
struct PtcLookup::Tree {
  std::vector<Vec3> positions;  // of the class's points, in cell order (non-finite ones last)
  std::vector<uint32_t> index;  // their indices in the cloud
  float maxRadius = 0;
  // The grid: cells of side cell; table maps a cell to its points
  // [begin, end), open addressing (key kEmpty: a free slot).
  static constexpr uint64_t kEmpty = ~uint64_t(0);
  static constexpr int64_t kCellLimit = (int64_t(1) << 20) - 1;  // cell coordinates clamp to +-this
  struct Slot {
    uint64_t key = kEmpty;
    uint32_t begin = 0, end = 0;
  };
  float cell = 0, inverse = 0;
  Vec3 lo{0}, hi{0};  // the grid's points' bounds
  std::vector<Slot> table;
  uint64_t mask = 0;
  int shift = 64;
  // The k-d tree over positions, made once on demand.
  Positions data{&positions};
  mutable std::once_flag kdOnce;
  mutable std::unique_ptr<KdTree> kd;

  Tree(std::vector<Vec3> p, std::vector<uint32_t> i, float r);
  const KdTree& Kd() const {
    std::call_once(kdOnce, [&] {
      kd = std::make_unique<KdTree>(3, data, nanoflann::KDTreeSingleIndexAdaptorParams(16));
      kd->buildIndex();
    });
    return *kd;
  }
  int64_t CellOf(float x) const {  // x finite; far cells clamp (the distance test still decides)
    return int64_t(std::clamp(std::floor(double(x) * double(inverse)), double(-kCellLimit), double(kCellLimit)));
  }
  static uint64_t Key(int64_t x, int64_t y, int64_t z) {
    return uint64_t(x + kCellLimit) | uint64_t(y + kCellLimit) << 21 | uint64_t(z + kCellLimit) << 42;
  }
  size_t Home(uint64_t key) const { return size_t((key * 0x9E3779B97F4A7C15ull) >> shift); }
  const Slot* Find(uint64_t key) const {
    for (size_t s = Home(key);; s = (s + 1) & mask) {
      if (table[s].key == key) return &table[s];
      if (table[s].key == kEmpty) return nullptr;
    }
  }
  // Whether the grid serves a search of radius r (a few cells a side).
  bool GridReaches(float r) const { return !table.empty() && double(r) * inverse <= 1; }
};

PtcLookup::Tree::Tree(std::vector<Vec3> p, std::vector<uint32_t> i, float r) : maxRadius(r) {
  // Radius 0 points (or none larger) get no grid: the k-d tree serves them.
  if (r > 0 && std::isfinite(r)) cell = 2 * r, inverse = 1 / cell;
  const auto finite = [](const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
  std::vector<std::pair<uint64_t, uint32_t>> keyed(p.size());
  for (size_t k = 0; k < p.size(); ++k)
    keyed[k] = {cell > 0 && finite(p[k]) ? Key(CellOf(p[k].x), CellOf(p[k].y), CellOf(p[k].z)) : kEmpty, uint32_t(k)};
  std::sort(keyed.begin(), keyed.end());
  positions.resize(p.size());
  index.resize(p.size());
  size_t cells = 0;
  lo = Vec3(std::numeric_limits<float>::infinity()), hi = -lo;
  for (size_t k = 0; k < keyed.size(); ++k) {
    positions[k] = p[keyed[k].second], index[k] = i[keyed[k].second];
    if (keyed[k].first != kEmpty) lo = glm::min(lo, positions[k]), hi = glm::max(hi, positions[k]);
    cells += keyed[k].first != kEmpty && (k == 0 || keyed[k].first != keyed[k - 1].first);
  }
  if (cells == 0) return;
  size_t size = 16;
  shift = 60;
  while (size < 2 * cells) size *= 2, --shift;
  table.assign(size, Slot{});
  mask = size - 1;
  for (size_t k = 0; k < keyed.size() && keyed[k].first != kEmpty;) {
    size_t end = k + 1;
    while (end < keyed.size() && keyed[end].first == keyed[k].first) ++end;
    size_t s = Home(keyed[k].first);
    while (table[s].key != kEmpty) s = (s + 1) & mask;
    table[s] = Slot{keyed[k].first, uint32_t(k), uint32_t(end)};
    k = end;
  }
}

float PtcLookupWeight(const Vec3& P, const Vec3& N, float filterRadius, const Vec3& pi, const Vec3& ni, float ri) {
  const float reach = std::max(ri, 0.f) + std::max(filterRadius, 0.f);
  const float d2 = Length2(pi - P);
  if (!(d2 < reach * reach)) return 0;
  const float q = 1 - d2 / (reach * reach);
  const float spatial = q * q;
  float agreement = 1;
  const float nn = Length2(N), mm = Length2(ni);
  if (nn > 0 && mm > 0) agreement = std::max(0.f, glm::dot(N, ni) / std::sqrt(nn * mm));
  return spatial * agreement * std::max(ri * ri, 1e-12f);
}

PtcLookup::PtcLookup(const PtcCloud& cloud) : cloud_(cloud) {
  float largest = 0;
  for (float r : cloud.radii) largest = std::max(largest, r);
  constexpr int kClasses = 12;
  std::vector<Vec3> positions[kClasses];
  std::vector<uint32_t> indices[kClasses];
  float classMax[kClasses] = {};
  for (size_t i = 0; i < cloud.size(); ++i) {
    const float r = std::max(cloud.radii[i], 0.f);
    // Class k holds radii in (largest / 2^(k+1), largest / 2^k]; the last, every smaller one.
    int k = kClasses - 1;
    if (r > 0 && largest > 0) k = std::clamp(int(std::floor(std::log2(largest / r))), 0, kClasses - 1);
    positions[k].push_back(cloud.positions[i]);
    indices[k].push_back(uint32_t(i));
    classMax[k] = std::max(classMax[k], r);
  }
  for (int k = 0; k < kClasses; ++k)
    if (!indices[k].empty())
      trees_.push_back(std::make_unique<Tree>(std::move(positions[k]), std::move(indices[k]), classMax[k]));
}

PtcLookup::~PtcLookup() = default;

void PtcLookup::Within(const Tree& tree, const Vec3& P, float r, std::vector<uint32_t>& indices) const {
  const float r2 = r * r;
  const bool finite = std::isfinite(P.x) && std::isfinite(P.y) && std::isfinite(P.z);
  // The bounds cover the finite points of a class with a grid (the others are never within r).
  if (finite && !tree.table.empty() &&
      (P.x + r < tree.lo.x || P.x - r > tree.hi.x || P.y + r < tree.lo.y || P.y - r > tree.hi.y ||
       P.z + r < tree.lo.z || P.z - r > tree.hi.z))
    return;  // no point of the class within r
  if (finite && tree.GridReaches(r)) {
    const int64_t x0 = tree.CellOf(P.x - r), x1 = tree.CellOf(P.x + r), y0 = tree.CellOf(P.y - r),
                  y1 = tree.CellOf(P.y + r), z0 = tree.CellOf(P.z - r), z1 = tree.CellOf(P.z + r);
    for (int64_t z = z0; z <= z1; ++z)
      for (int64_t y = y0; y <= y1; ++y)
        for (int64_t x = x0; x <= x1; ++x) {
          const Tree::Slot* slot = tree.Find(Tree::Key(x, y, z));
          if (!slot) continue;
          for (uint32_t k = slot->begin; k < slot->end; ++k)
            if (Length2(tree.positions[k] - P) < r2) indices.push_back(tree.index[k]);
        }
    return;
  }
  thread_local std::vector<std::pair<uint32_t, float>> matches;
  matches.clear();
  nanoflann::SearchParams params(32, 0, false);
  tree.Kd().radiusSearch(&P.x, r2, matches, params);
  for (const auto& m : matches)
    if (m.second < r2) indices.push_back(tree.index[m.first]);
}

void PtcLookup::PointsWithin(const Vec3& P, float r, std::vector<uint32_t>& indices) const {
  indices.clear();
  if (!(r > 0)) return;
  for (const auto& tree : trees_) Within(*tree, P, r, indices);
}

PtcLookupResult PtcLookup::Lookup(const Vec3& P, const Vec3& N, float filterRadius, std::span<const int> channels,
                                  float* out) const {
  int total = 0;
  for (int c : channels) total += cloud_.header.variables[size_t(c)].size();
  std::fill(out, out + total, 0.f);
  PtcLookupResult result;
  if (trees_.empty()) return result;

  thread_local std::vector<uint32_t> near;
  thread_local std::vector<double> sum;
  near.clear();
  for (const auto& tree : trees_) {
    const float reach = tree->maxRadius + std::max(filterRadius, 0.f);
    if (reach > 0) Within(*tree, P, reach, near);
  }
  sum.assign(size_t(total), 0.0);
  double wsum = 0;
  for (uint32_t i : near) {
    const float w = PtcLookupWeight(P, N, filterRadius, cloud_.positions[i], cloud_.normals[i], cloud_.radii[i]);
    if (w <= 0) continue;
    ++result.contributors;
    wsum += w;
    int k = 0;
    for (int c : channels) {
      const int sz = cloud_.header.variables[size_t(c)].size();
      const float* v = cloud_.channels[size_t(c)].data() + size_t(i) * sz;
      for (int j = 0; j < sz; ++j) sum[size_t(k++)] += double(w) * v[j];
    }
  }
  if (wsum > 0) {
    for (int k = 0; k < total; ++k) out[k] = float(sum[size_t(k)] / wsum);
    return result;
  }
  // Nothing in reach: the nearest point (the smallest index among equally
  // near ones). Searched within ever larger distances, every class each
  // time, so that the nearest point within one is the nearest of all: the
  // grids and bounds answer the near ones, where finding it in each
  // class's k-d tree built all the trees and searched each (a tenth of the
  // Buddha's BakeSHLighting, whose mesh vertices between the baked disks
  // reach none).
  uint32_t idx = 0;
  float d2 = std::numeric_limits<float>::infinity();
  float r = std::numeric_limits<float>::infinity();
  for (const auto& tree : trees_)
    if (tree->maxRadius > 0) r = std::min(r, tree->maxRadius);
  for (int step = 0; step < 8 && std::isfinite(r) && !std::isfinite(d2); ++step, r *= 2) {
    near.clear();
    for (const auto& tree : trees_) Within(*tree, P, r, near);
    for (uint32_t i : near) {
      const float d = Length2(cloud_.positions[i] - P);
      if (d < d2 || (d == d2 && i < idx)) idx = i, d2 = d;
    }
  }
  if (!std::isfinite(d2))  // far from every point: each class's nearest
    for (const auto& tree : trees_) {
      uint32_t i = 0;
      float d = 0;
      tree->Kd().knnSearch(&P.x, 1, &i, &d);
      const uint32_t ci = tree->index[i];
      if (d < d2 || (d == d2 && ci < idx)) idx = ci, d2 = d;
    }
  result.fallback = true;
  int k = 0;
  for (int c : channels) {
    const int sz = cloud_.header.variables[size_t(c)].size();
    const float* v = cloud_.channels[size_t(c)].data() + size_t(idx) * sz;
    for (int j = 0; j < sz; ++j) out[k++] = v[j];
  }
  return result;
}

}  // namespace shl
