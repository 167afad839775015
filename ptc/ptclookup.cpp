#include "ptc/ptclookup.h"

#include <nanoflann.hpp>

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
  Positions data;
  KdTree index;
  explicit Tree(const std::vector<Vec3>& p)
      : data{&p}, index(3, data, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    index.buildIndex();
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
  for (float r : cloud.radii) maxRadius_ = std::max(maxRadius_, r);
  if (cloud.size()) tree_ = std::make_unique<Tree>(cloud.positions);
}

PtcLookup::~PtcLookup() = default;

void PtcLookup::PointsWithin(const Vec3& P, float r, std::vector<uint32_t>& indices) const {
  indices.clear();
  if (!tree_ || !(r > 0)) return;
  thread_local std::vector<std::pair<uint32_t, float>> matches;
  matches.clear();
  nanoflann::SearchParams params(32, 0, false);
  tree_->index.radiusSearch(&P.x, r * r, matches, params);
  for (const auto& m : matches)
    if (m.second < r * r) indices.push_back(m.first);
}

PtcLookupResult PtcLookup::Lookup(const Vec3& P, const Vec3& N, float filterRadius, std::span<const int> channels,
                                  float* out) const {
  int total = 0;
  for (int c : channels) total += cloud_.header.variables[size_t(c)].size();
  std::fill(out, out + total, 0.f);
  PtcLookupResult result;
  if (!tree_) return result;

  thread_local std::vector<uint32_t> near;
  thread_local std::vector<double> sum;
  PointsWithin(P, maxRadius_ + std::max(filterRadius, 0.f), near);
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
  float d2 = 0;
  tree_->index.knnSearch(&P.x, 1, &idx, &d2);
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
