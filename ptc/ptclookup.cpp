#include "ptc/ptclookup.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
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

struct PtcLookup::Tree {
  std::vector<Vec3> positions;  // of the class's points
  std::vector<uint32_t> index;  // their indices in the cloud
  float maxRadius = 0;
  Positions data{&positions};
  KdTree kd;
  Tree(std::vector<Vec3> p, std::vector<uint32_t> i, float r)
      : positions(std::move(p)), index(std::move(i)), maxRadius(r),
        kd(3, data, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    kd.buildIndex();
  }
};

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
  thread_local std::vector<std::pair<uint32_t, float>> matches;
  matches.clear();
  nanoflann::SearchParams params(32, 0, false);
  tree.kd.radiusSearch(&P.x, r * r, matches, params);
  for (const auto& m : matches)
    if (m.second < r * r) indices.push_back(tree.index[m.first]);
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
  // Nothing in reach: the nearest point.
  uint32_t idx = 0;
  float d2 = std::numeric_limits<float>::infinity();
  for (const auto& tree : trees_) {
    uint32_t i = 0;
    float d = 0;
    tree->kd.knnSearch(&P.x, 1, &i, &d);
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
