#include "pointbased/pointbased.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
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

float DistanceToBox(const Vec3& lo, const Vec3& hi, const Vec3& p) {
  return glm::length(glm::max(glm::max(lo - p, p - hi), Vec3(0)));
}

// Angular radius of a disk of (projected) area a seen from distance d: that
// of a sphere-like disk of the same area face-on, exact on its axis and
// never more than a hemisphere however near it is.

// Disks within this fraction of their distance (plus their size) behind the
// first of a pixel's layer belong to the same layer (raster.h): a surface
// seen at an angle spans a range of depths within one pixel.
constexpr float kLayerDepth = 0.25f;

float AngularRadius(float projectedArea, float d) { return std::atan(std::sqrt(projectedArea / kPiF) / d); }

}  // namespace

void PointBasedShader::Collect(const SurfelTree& tree, const Vec3& P, const Vec3& N) {
  const auto& nodes = tree.nodes();
  const auto& surfels = tree.surfels();
  const Sides sides = options_.sides;
  stack_.clear();
  stack_.push_back(0);
  float y[kClusterCoeffs];
  while (!stack_.empty()) {
    const SurfelTree::Node& node = nodes[stack_.back()];
    stack_.pop_back();
    // Nothing of a node under the tangent plane is seen (disk centres below it are skipped).
    if (HighestAbove(node.lo, node.hi, P, N) <= 0) continue;
    if (DistanceToBox(node.lo, node.hi, P) > options_.maxDist) continue;
    if (node.leaf) {
      for (uint32_t k = node.first; k < node.first + node.count; ++k) {
        const Surfel& s = surfels[k];
        const Vec3 v = s.position - P;
        const float d = glm::length(v);
        if (!(d > 0) || glm::dot(N, v) <= 0 || d > options_.maxDist) continue;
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
    const Vec3 v = node.centroid - P;
    const float d = glm::length(v);
    const float extent = 0.5f * glm::length(node.hi - node.lo) + node.maxRadius;
    // A cluster must be small in both senses: its projected area (what it
    // covers) and its bounding sphere (how far apart its disks are: a wall
    // seen edge-on covers little but spans a long line, and one circle at
    // its centroid would misplace it and underestimate its near part).
    if (d > extent && kPiF * extent * extent < options_.maxSolidAngle * d * d) {
      const Vec3 w = -v / d;
      const bool exact = SurfelTree::OneSided(node, w);
      if (!exact) ClusterBasis(w, y);
      const float area = SurfelTree::ProjectedArea(node, w, exact ? nullptr : y, sides);
      if (area / (d * d) < options_.maxSolidAngle) {
        if (area > 0 && d <= options_.maxDist) {
          const Vec3 power = SurfelTree::ProjectedPower(node, w, exact ? nullptr : y);
          drawn_.push_back({d, v / d, AngularRadius(area, d), glm::min(power / area, Vec3(1e30f)), extent});
          ++counts_.clusters;
        }
        continue;
      }
    }
    for (uint32_t c = node.first; c < node.first + node.count; ++c) stack_.push_back(c);
  }
}

PointBasedResult PointBasedShader::Shade(const SurfelTree& tree, const Vec3& P, const Vec3& Nin) {
  ++counts_.points;
  PointBasedResult out;
  const float len = glm::length(Nin);
  if (!(len > 0) || !std::isfinite(len) || !IsFinite(P)) return out;
  const Vec3 N = Nin / len;
  drawn_.clear();
  const Vec3 from = P + options_.bias * N;
  if (!IsFinite(from)) return out;  // a NaN bias
  if (!tree.empty()) Collect(tree, from, N);
  // Nearest first, so nearer disks hide what is behind them (sorting small
  // keys, not the records).
  order_.resize(drawn_.size());
  for (size_t k = 0; k < drawn_.size(); ++k) order_[k] = {drawn_[k].distance, uint32_t(k)};
  std::sort(order_.begin(), order_.end());
  raster_.Clear();
  for (const auto& [distance, k] : order_) {
    const Drawn& d = drawn_[k];
    raster_.AddDisk(d.direction, d.radius, d.colour, d.distance, 2 * d.size + kLayerDepth * d.distance);
  }
  const CubeRaster::Coverage c = raster_.Integrate(N, options_.coneAngle, options_.environment);
  out.occlusion = c.occlusion;
  out.indirect = c.colour;
  return out;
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
