#include "pointbased/pointbased.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>

namespace shl::pointbased {

PointBasedShader::PointBasedShader(const PointBasedOptions& options)
    : options_(options), raster_(options.resolution) {}

namespace {

// The largest and smallest values of dot(n, x - p) over a box: whether a
// node lies entirely below the point's tangent plane.
float HighestAbove(const Vec3& lo, const Vec3& hi, const Vec3& p, const Vec3& n) {
  const Vec3 centre = 0.5f * (lo + hi), half = 0.5f * (hi - lo);
  return glm::dot(n, centre - p) + glm::dot(glm::abs(n), half);
}

Vec3 OutsideBox(const Vec3& lo, const Vec3& hi, const Vec3& p) { return glm::max(glm::max(lo - p, p - hi), Vec3(0)); }

float DistanceToBox(const Vec3& lo, const Vec3& hi, const Vec3& p) { return glm::length(OutsideBox(lo, hi, p)); }

// The largest sine of the angle between a node's disk normals and the line
// of n: how far a disk of radius r can rise above the plane its centre is
// in, as a fraction of r (0 for disks parallel to the tangent plane).
float LargestTilt(const SurfelTree::Node& node, const Vec3& n) {
  const float l = node.normalLength;
  if (node.coneCos <= 0 || !(l > 0)) return 1;
  const float cosBeta = std::abs(glm::dot(node.areaNormal, n)) / l;  // the axis against the line of n
  const float sinGamma = node.sinCone;
  if (cosBeta <= sinGamma) return 1;  // some normal is perpendicular to n
  const float sinBeta = std::sqrt(std::max(0.0f, 1 - cosBeta * cosBeta));
  return std::min(1.0f, sinBeta * node.coneCos + cosBeta * sinGamma);  // sin(beta + gamma)
}

// Disks that rise no higher above the tangent plane than this fraction of
// their distance (or, for a node around the point, of its size) are seen
// within a milliradian of the horizon, where the cosine weight is nothing:
// they are left out. Chiefly the surface the point lies on: its own disks
// are in the tangent plane, and drawing them (as slivers on the horizon)
// was most of the work.
constexpr float kGrazing = 1e-3f;

// Angular radius of a disk of (projected) area a seen from distance d: that
// of a sphere-like disk of the same area face-on, exact on its axis and
// never more than a hemisphere however near it is.

// Disks within this fraction of their distance (plus their size) behind the
// first of a pixel's layer belong to the same layer (raster.h): a surface
// seen at an angle spans a range of depths within one pixel.
constexpr float kLayerDepth = 0.25f;

float AngularRadius(float projectedArea, float d) { return std::atan(std::sqrt(projectedArea / kPiF) / d); }

// Whether a node is hidden from a point: under its tangent plane, or no
// higher above it than the grazing slab.
bool Hidden(const SurfelTree::Node& node, float extent, const Vec3& P, const Vec3& N) {
  const float highest = HighestAbove(node.lo, node.hi, P, N);
  if (highest <= 0) return true;
  // Most nodes rise well above the slab: that is clear from squares alone
  // (with a margin against rounding, so that the exact test below decides
  // every case near the edge).
  const Vec3 out = OutsideBox(node.lo, node.hi, P);
  if (highest * highest > 1.0001f * kGrazing * kGrazing * std::max(glm::dot(out, out), extent * extent)) return false;
  return highest + node.maxRadius * LargestTilt(node, N) <=
         kGrazing * std::max(std::sqrt(glm::dot(out, out)), extent);
}

// A group's far cluster is seen from each of its points within
// spread / distance radians of the direction from the centre, where its
// projected area and colour are evaluated: at most this.
constexpr float kParallax = 0.1f;

// 10 bits of each coordinate interleaved: points close in the key are
// close in space.
uint64_t MortonKey(const Vec3& p, const Vec3& lo, const Vec3& scale) {
  uint64_t key = 0;
  uint32_t q[3];
  for (int a = 0; a < 3; ++a) q[a] = uint32_t(std::clamp((p[a] - lo[a]) * scale[a], 0.0f, 1023.0f));
  for (int bit = 9; bit >= 0; --bit)
    for (int a = 0; a < 3; ++a) key = key << 1 | ((q[a] >> bit) & 1u);
  return key;
}

// Sorts (distance, index) pairs as std::sort would (by distance, then by
// index; the indices come in ascending order) with a stable radix sort of
// the distances' bits, which order non-negative floats as integers: a
// point's two thousand circles sort in a fifth of the time.
void SortByDistance(std::vector<std::pair<float, uint32_t>>& keys, std::vector<std::pair<float, uint32_t>>& scratch) {
  const size_t n = keys.size();
  if (n < 64) {
    std::sort(keys.begin(), keys.end());
    return;
  }
  uint32_t counts[4][256] = {};
  for (const auto& k : keys) {
    uint32_t bits;
    std::memcpy(&bits, &k.first, 4);
    for (int b = 0; b < 4; ++b) ++counts[b][(bits >> (8 * b)) & 255u];
  }
  scratch.resize(n);
  for (int b = 0; b < 4; ++b) {
    uint32_t* count = counts[b];
    if (std::find(count, count + 256, uint32_t(n)) != count + 256) continue;  // one value of this byte
    uint32_t offset = 0;
    for (int v = 0; v < 256; ++v) offset += std::exchange(count[v], offset);
    for (const auto& k : keys) {
      uint32_t bits;
      std::memcpy(&bits, &k.first, 4);
      scratch[count[(bits >> (8 * b)) & 255u]++] = k;
    }
    keys.swap(scratch);
  }
}

}  // namespace

PointBasedShader::Fit PointBasedShader::AddCluster(const SurfelTree::Node& node, float extent, const Vec3& from,
                                                   float spread) {
  const Vec3 v = node.centroid - from;
  const float d = glm::length(v), nearest = d - spread, furthest = d + spread;
  const float most = options_.maxSolidAngle;
  // A cluster must be small in both senses: its projected area (what it
  // covers) and its bounding sphere (how far apart its disks are: a wall
  // seen edge-on covers little but spans a long line, and one circle at
  // its centroid would misplace it and underestimate its near part).
  if (!(furthest > extent) || kPiF * extent * extent >= most * furthest * furthest) return Fit::None;
  const Fit partly = spread > 0 ? Fit::Some : Fit::None;
  if (!(nearest > extent) || kPiF * extent * extent >= most * nearest * nearest) return partly;
  if (spread > kParallax * nearest) return partly;
  const Vec3 w = -v / d;
  const bool exact = SurfelTree::OneSided(node, w);
  float y[kClusterCoeffs];
  if (!exact) ClusterBasis(w, y);
  const float area = SurfelTree::ProjectedArea(node, w, exact ? nullptr : y, options_.sides);
  if (area >= most * nearest * nearest) return area < most * furthest * furthest ? partly : Fit::None;
  // Beyond maxdist: left out (a group leaves it to each point).
  if (furthest > options_.maxDist) return spread > 0 ? Fit::Some : Fit::Drawn;
  if (area > 0) {
    const Vec3 colour = glm::min(SurfelTree::ProjectedPower(node, w, exact ? nullptr : y) / area, Vec3(1e30f));
    if (spread > 0) {
      far_.push_back({node.centroid, std::sqrt(area / kPiF), colour, extent});
    } else {
      drawn_.push_back({d, v / d, AngularRadius(area, d), colour, extent});
      ++counts_.clusters;
    }
  }
  return Fit::Drawn;
}

void PointBasedShader::Collect(const SurfelTree& tree, const Vec3& P, const Vec3& N,
                               const std::vector<uint32_t>& start) {
  const auto& nodes = tree.nodes();
  const auto& surfels = tree.surfels();
  const Sides sides = options_.sides;
  const bool limited = std::isfinite(options_.maxDist);  // else no node is too far
  stack_.assign(start.begin(), start.end());  // empty: nothing (a group's far field took all)
  while (!stack_.empty()) {
    const SurfelTree::Node& node = nodes[stack_.back()];
    stack_.pop_back();
    ++counts_.nodes;
    if (limited && DistanceToBox(node.lo, node.hi, P) > options_.maxDist) continue;
    // Nothing of a node under the tangent plane is seen (disk centres below it are skipped).
    const float extent = node.extent;
    if (Hidden(node, extent, P, N) || (!node.leaf && AddCluster(node, extent, P, 0) == Fit::Drawn)) continue;
    // A leaf: its disks one by one (near enough to open its parent, a few
    // disks as one circle tile the raster worse: the wall test loses 0.05).
    if (node.leaf) {
      for (uint32_t k = node.first; k < node.first + node.count; ++k) {
        const Surfel& s = surfels[k];
        const Vec3 v = s.position - P;
        const float d = glm::length(v), height = glm::dot(N, v);
        if (!(d > 0) || height <= 0 || d > options_.maxDist) continue;
        const float cosTilt = glm::dot(s.normal, N);
        const float rim = height + std::sqrt(std::max(0.0f, 1 - cosTilt * cosTilt) * s.area / kPiF);
        if (rim <= kGrazing * d) continue;
        const Vec3 w = -v / d;  // from the disk towards the point
        const float c = glm::dot(s.normal, w);
        const float seen = sides == Sides::Front ? std::max(c, 0.0f) : sides == Sides::Back ? std::max(-c, 0.0f) : std::abs(c);
        if (seen <= 0) continue;
        drawn_.push_back({d, v / d, AngularRadius(s.area * seen, d), c > 0 ? s.radiosity : Vec3(0),
                          std::sqrt(s.area / kPiF)});
        ++counts_.disks;
      }
      continue;
    }
    for (uint32_t c = node.first; c < node.first + node.count; ++c) stack_.push_back(c);
  }
}

void PointBasedShader::CollectFar(const SurfelTree& tree, const Vec3* P, const Vec3* N, size_t n, const Vec3& centre,
                                  float spread) {
  const auto& nodes = tree.nodes();
  frontier_.clear();
  const bool limited = std::isfinite(options_.maxDist);  // else no node is too far
  stack_.assign(1, 0);
  while (!stack_.empty()) {
    const uint32_t index = stack_.back();
    const SurfelTree::Node& node = nodes[index];
    stack_.pop_back();
    ++counts_.nodes;
    if (limited && DistanceToBox(node.lo, node.hi, centre) > options_.maxDist + spread) continue;
    const float extent = node.extent;
    bool hidden = true;
    for (size_t i = 0; i < n && hidden; ++i) hidden = Hidden(node, extent, P[i], N[i]);
    if (hidden) continue;
    const Fit fit = node.leaf ? Fit::Some : AddCluster(node, extent, centre, spread);
    if (fit == Fit::Drawn) continue;
    // A node that some point of the group may draw as one cluster is left
    // to each point, as are leaves; nodes too big for every point open.
    if (node.leaf || fit == Fit::Some) {
      frontier_.push_back(index);
      continue;
    }
    for (uint32_t c = node.first; c < node.first + node.count; ++c) stack_.push_back(c);
  }
}

void PointBasedShader::Draw(CubeRaster& raster) {
  // Nearest first, so nearer disks hide what is behind them (sorting small
  // keys, not the records).
  order_.resize(drawn_.size());
  for (size_t k = 0; k < drawn_.size(); ++k) order_[k] = {drawn_[k].distance, uint32_t(k)};
  SortByDistance(order_, orderScratch_);
  raster.Clear();
  for (const auto& [distance, k] : order_) {
    const Drawn& d = drawn_[k];
    raster.AddDisk(d.direction, d.radius, d.colour, d.distance, 2 * d.size + kLayerDepth * d.distance);
  }
  drawn_.clear();
}

PointBasedResult PointBasedShader::ShadeOne(const SurfelTree& tree, const Vec3& from, const Vec3& N, bool shared) {
  drawn_.clear();
  static const std::vector<uint32_t> kRoot{0};
  if (!tree.empty()) Collect(tree, from, N, shared ? frontier_ : kRoot);
  if (shared)
    for (const FarCluster& f : far_) {
      const Vec3 v = f.centroid - from;
      if (glm::dot(N, v) <= 0) continue;  // under the tangent plane
      const float d = glm::length(v);
      drawn_.push_back({d, v / d, std::atan(f.reach / d), f.colour, f.size});
      ++counts_.clusters;
    }
  Draw(raster_);
  const CubeRaster::Coverage c = raster_.Integrate(N, options_.coneAngle, options_.environment);
  return {c.occlusion, c.colour};
}

PointBasedResult PointBasedShader::Shade(const SurfelTree& tree, const Vec3& P, const Vec3& Nin) {
  ++counts_.points;
  const float len = glm::length(Nin);
  if (!(len > 0) || !std::isfinite(len) || !IsFinite(P)) return {};
  const Vec3 N = Nin / len;
  const Vec3 from = P + options_.bias * N;
  if (!IsFinite(from)) return {};  // a NaN bias
  return ShadeOne(tree, from, N, false);
}

void PointBasedShader::ShadeMany(const SurfelTree& tree, const Vec3* P, const Vec3* N, size_t n,
                                 PointBasedResult* out) {
  // The points that can be shaded, moved by the bias, in Morton order.
  groupOrder_.clear(), groupP_.clear(), groupN_.clear();
  Vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (size_t i = 0; i < n; ++i) {
    out[i] = {};
    const float len = glm::length(N[i]);
    if (!(len > 0) || !std::isfinite(len) || !IsFinite(P[i])) continue;
    const Vec3 from = P[i] + options_.bias * (N[i] / len);
    if (!IsFinite(from)) continue;
    groupOrder_.push_back(uint32_t(i));
    groupP_.push_back(from), groupN_.push_back(N[i] / len);
    lo = glm::min(lo, from), hi = glm::max(hi, from);
  }
  counts_.points += n;
  const size_t m = groupOrder_.size();
  if (m == 0) return;
  const Vec3 scale = 1023.0f / glm::max(hi - lo, Vec3(1e-30f));
  keys_.resize(m);
  for (size_t k = 0; k < m; ++k) keys_[k] = {MortonKey(groupP_[k], lo, scale), uint32_t(k)};
  std::sort(keys_.begin(), keys_.end());
  std::vector<Vec3> ps, ns;
  for (size_t g = 0; g < m; g += kGroupSize) {
    const size_t count = std::min(kGroupSize, m - g);
    ps.clear(), ns.clear();
    Vec3 centre(0);
    for (size_t k = g; k < g + count; ++k) {
      const size_t j = keys_[k].second;
      ps.push_back(groupP_[j]), ns.push_back(groupN_[j]), centre += groupP_[j];
    }
    centre /= float(count);
    float spread = 0;
    for (const Vec3& p : ps) spread = std::max(spread, glm::length(p - centre));
    const bool share = count > 1 && !tree.empty();
    far_.clear();
    if (share) CollectFar(tree, ps.data(), ns.data(), count, centre, spread);
    for (size_t k = 0; k < count; ++k) {
      const size_t j = keys_[g + k].second;
      out[groupOrder_[j]] = ShadeOne(tree, ps[k], ns[k], share);
    }
  }
}

namespace {

struct CachedCloud {
  int64_t mtime = 0, size = 0;
  std::shared_ptr<const SurfelTree> tree;  // null: unreadable (warned)
};
std::mutex gCloudsMutex;
std::map<std::string, CachedCloud> gClouds;

}  // namespace

std::shared_ptr<const SurfelTree> OpenSurfelCloud(const std::string& path) {
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;
  const int64_t mtime = exists ? int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec : -1;
  const int64_t size = exists ? int64_t(st.st_size) : -1;
  // One reader at a time: the first shading threads of a frame all ask for
  // the same file, and it is read once.
  std::lock_guard<std::mutex> lock(gCloudsMutex);
  auto it = gClouds.find(path);
  if (it != gClouds.end() && it->second.mtime == mtime && it->second.size == size) return it->second.tree;
  CachedCloud& entry = gClouds[path];
  entry = CachedCloud{mtime, size, nullptr};
  auto fail = [&](const std::string& why) {
    Warning({}, "point-based occlusion: " + why + " (occlusion 0, no indirect light)");
    return nullptr;
  };
  if (!exists) return fail(path + ": no such file");
  if (!S_ISREG(st.st_mode)) return fail(path + ": not a regular file");
  auto cloud = LoadPtc(path);
  if (!cloud) return fail(cloud.message());
  bool usedRadii = false;
  auto tree = SurfelTree::FromCloud(*cloud, &usedRadii);
  if (!tree) return fail(path + ": " + tree.message());
  if (usedRadii)
    Warning({}, "point-based occlusion: " + path + ": no \"_area\" channel; the disks' areas are pi radius^2");
  entry.tree = std::make_shared<const SurfelTree>(std::move(*tree));
  return entry.tree;
}

void ForgetSurfelClouds() {
  std::lock_guard<std::mutex> lock(gCloudsMutex);
  gClouds.clear();
}

}  // namespace shl::pointbased
