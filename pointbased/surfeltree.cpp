#include "pointbased/surfeltree.h"

#include <algorithm>
#include <cmath>

#include "shadeops/sh/basis.h"

namespace shl::pointbased {

void ClusterBasis(const Vec3& w, float* out) { ShEvalFast(3, w, out); }

namespace {

// Band l's factor of the clamped cosine max(0, n . w) in SH: its
// coefficients are kCosineBand[l] * Y_lm(n) (Ramamoorthi and Hanrahan's
// A_l: pi, 2pi/3, pi/4).
constexpr float kCosineBand[3] = {kPiF, 2 * kPiF / 3, kPiF / 4};

int BandOf(int i) { return i == 0 ? 0 : i < 4 ? 1 : 2; }

bool Valid(const Surfel& s) {
  return IsFinite(s.position) && IsFinite(s.normal) && IsFinite(s.radiosity) && std::isfinite(s.area) &&
         s.area > 0 && glm::length(s.normal) > 0;
}

}  // namespace

SurfelTree SurfelTree::Build(std::vector<Surfel> surfels) {
  SurfelTree t;
  for (Surfel& s : surfels)
    if (Valid(s)) {
      s.normal = glm::normalize(s.normal);
      t.surfels_.push_back(s);
    }
  if (t.surfels_.empty()) return t;
  t.nodes_.reserve(2 * t.surfels_.size() / kLeafSize + 8);
  t.nodes_.emplace_back();
  t.BuildNode(0, 0, uint32_t(t.surfels_.size()), 0);
  return t;
}

void SurfelTree::BuildNode(uint32_t index, uint32_t first, uint32_t count, int depth) {
  Vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (uint32_t k = first; k < first + count; ++k)
    lo = glm::min(lo, surfels_[k].position), hi = glm::max(hi, surfels_[k].position);
  const bool degenerate = hi.x <= lo.x && hi.y <= lo.y && hi.z <= lo.z;  // all disks at one place
  if (count <= kLeafSize || depth >= 32 || degenerate) {
    Node& n = nodes_[index];
    n.lo = lo, n.hi = hi, n.first = first, n.count = count, n.leaf = true;
    Summarise(n);
    return;
  }
  // Split into the octants around the bound's centre: three partitions.
  const Vec3 mid = 0.5f * (lo + hi);
  auto begin = surfels_.begin() + first, end = begin + count;
  std::array<decltype(begin), 9> cut;
  cut[0] = begin, cut[8] = end;
  cut[4] = std::partition(begin, end, [&](const Surfel& s) { return s.position.x < mid.x; });
  for (int h = 0; h < 2; ++h)
    cut[2 + 4 * h] = std::partition(cut[4 * h], cut[4 * h + 4], [&](const Surfel& s) { return s.position.y < mid.y; });
  for (int q = 0; q < 4; ++q)
    cut[1 + 2 * q] = std::partition(cut[2 * q], cut[2 * q + 2], [&](const Surfel& s) { return s.position.z < mid.z; });
  std::vector<std::pair<uint32_t, uint32_t>> ranges;  // nonempty octants
  for (int o = 0; o < 8; ++o)
    if (cut[o + 1] > cut[o]) ranges.push_back({uint32_t(cut[o] - surfels_.begin()), uint32_t(cut[o + 1] - cut[o])});
  // Children are contiguous: reserve their slots, then fill each.
  const uint32_t children = uint32_t(nodes_.size());
  nodes_.resize(nodes_.size() + ranges.size());
  for (size_t c = 0; c < ranges.size(); ++c)
    BuildNode(children + uint32_t(c), ranges[c].first, ranges[c].second, depth + 1);
  Node& n = nodes_[index];
  n.lo = lo, n.hi = hi, n.first = children, n.count = uint32_t(ranges.size()), n.leaf = false;
  Summarise(n);
}

void SurfelTree::Summarise(Node& n) const {
  n.area = 0, n.maxRadius = 0, n.centroid = Vec3(0), n.areaNormal = Vec3(0);
  for (Vec3& p : n.powerNormal) p = Vec3(0);
  n.front.fill(0);
  for (ClusterSh& p : n.power) p.fill(0);
  if (n.leaf) {
    for (uint32_t k = n.first; k < n.first + n.count; ++k) {
      const Surfel& s = surfels_[k];
      float y[kClusterCoeffs];
      ClusterBasis(s.normal, y);
      for (int i = 0; i < kClusterCoeffs; ++i) {
        const float c = s.area * kCosineBand[BandOf(i)] * y[i];
        n.front[i] += c;
        for (int ch = 0; ch < 3; ++ch) n.power[ch][i] += c * s.radiosity[ch];
      }
      n.area += s.area;
      n.centroid += s.area * s.position;
      n.maxRadius = std::max(n.maxRadius, std::sqrt(s.area / kPiF));
      n.areaNormal += s.area * s.normal;
      for (int ch = 0; ch < 3; ++ch) n.powerNormal[ch] += s.area * s.radiosity[ch] * s.normal;
    }
    const float l = glm::length(n.areaNormal);
    const Vec3 axis = l > 0 ? n.areaNormal / l : Vec3(0, 0, 1);
    n.coneCos = 1;
    for (uint32_t k = n.first; k < n.first + n.count; ++k)
      n.coneCos = std::min(n.coneCos, glm::dot(axis, surfels_[k].normal));
  } else {
    for (uint32_t c = n.first; c < n.first + n.count; ++c) {
      const Node& child = nodes_[c];
      for (int i = 0; i < kClusterCoeffs; ++i) {
        n.front[i] += child.front[i];
        for (int ch = 0; ch < 3; ++ch) n.power[ch][i] += child.power[ch][i];
      }
      n.area += child.area;
      n.centroid += child.area * child.centroid;
      n.maxRadius = std::max(n.maxRadius, child.maxRadius);
      n.areaNormal += child.areaNormal;
      for (int ch = 0; ch < 3; ++ch) n.powerNormal[ch] += child.powerNormal[ch];
    }
    // The cone around the new axis holding the children's cones.
    const float l = glm::length(n.areaNormal);
    const Vec3 axis = l > 0 ? n.areaNormal / l : Vec3(0, 0, 1);
    float angle = 0;
    for (uint32_t c = n.first; c < n.first + n.count; ++c) {
      const SurfelTree::Node& child = nodes_[c];
      const float cl = glm::length(child.areaNormal);
      const float toChild = cl > 0 ? std::acos(std::clamp(glm::dot(axis, child.areaNormal / cl), -1.0f, 1.0f)) : kPiF;
      angle = std::max(angle, toChild + std::acos(std::clamp(child.coneCos, -1.0f, 1.0f)));
    }
    n.coneCos = angle >= kPiF ? -1.0f : std::cos(angle);
  }
  n.centroid = n.area > 0 ? n.centroid / n.area : 0.5f * (n.lo + n.hi);
  n.extent = 0.5f * glm::length(n.hi - n.lo) + n.maxRadius;
  n.normalLength = glm::length(n.areaNormal);
  n.sinCone = std::sqrt(std::max(0.0f, 1 - n.coneCos * n.coneCos));
}

bool SurfelTree::OneSided(const Node& n, const Vec3& w) {
  if (n.coneCos <= 0) return false;
  // The normals are within gamma of the axis; w is at angle beta from it:
  // no normal is perpendicular to w when |beta - pi/2| > gamma, that is
  // |cos beta| > sin gamma.
  if (!(n.normalLength > 0)) return false;
  const float cosBeta = glm::dot(n.areaNormal, w) / n.normalLength;
  return std::abs(cosBeta) > n.sinCone;
}

float SurfelTree::ProjectedArea(const Node& n, const Vec3& w, const float* y, Sides sides) {
  if (OneSided(n, w)) {
    const float s = glm::dot(n.areaNormal, w);  // > 0: all front sides face w
    return sides == Sides::Front ? std::max(s, 0.0f) : sides == Sides::Back ? std::max(-s, 0.0f) : std::abs(s);
  }
  float even = 0, odd = 0;  // bands 0 and 2, band 1
  for (int i = 0; i < kClusterCoeffs; ++i) (BandOf(i) == 1 ? odd : even) += n.front[i] * y[i];
  // front(w) = even + odd, back(w) = front(-w) = even - odd.
  const float front = std::max(0.0f, even + odd), back = std::max(0.0f, even - odd);
  return sides == Sides::Front ? front : sides == Sides::Back ? back : front + back;
}

Vec3 SurfelTree::ProjectedPower(const Node& n, const Vec3& w, const float* y) {
  Vec3 p(0);
  if (OneSided(n, w)) {
    if (glm::dot(n.areaNormal, w) <= 0) return p;  // only backs are seen
    for (int ch = 0; ch < 3; ++ch) p[ch] = std::max(0.0f, glm::dot(n.powerNormal[ch], w));
    return p;
  }
  for (int ch = 0; ch < 3; ++ch) {
    float s = 0;
    for (int i = 0; i < kClusterCoeffs; ++i) s += n.power[ch][i] * y[i];
    p[ch] = std::max(0.0f, s);
  }
  return p;
}

Expected<SurfelTree> SurfelTree::FromCloud(const PtcCloud& cloud, bool* usedRadii) {
  const int area = cloud.ChannelIndex("_area"), radiosity = cloud.ChannelIndex("_radiosity");
  if (area >= 0 && cloud.header.variables[size_t(area)].size() != 1)
    return Error{"\"_area\" is not a float"};
  if (radiosity >= 0 && cloud.header.variables[size_t(radiosity)].size() != 3)
    return Error{"\"_radiosity\" is not a color"};
  if (usedRadii) *usedRadii = area < 0;
  std::vector<Surfel> surfels(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    Surfel& s = surfels[i];
    s.position = cloud.positions[i];
    s.normal = cloud.normals[i];
    s.area = area >= 0 ? cloud.channels[size_t(area)][i] : kPiF * cloud.radii[i] * cloud.radii[i];
    if (radiosity >= 0)
      for (int c = 0; c < 3; ++c) s.radiosity[c] = cloud.channels[size_t(radiosity)][i * 3 + size_t(c)];
  }
  return Build(std::move(surfels));
}

}  // namespace shl::pointbased
