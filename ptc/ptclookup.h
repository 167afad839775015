// texture3d-style lookups in a point cloud: a k-d tree over the positions
// (built once; all lookups are const and may run concurrently from any number
// of threads) and a filter that blends the channels of nearby points.
#pragma once

#include <memory>
#include <span>

#include "ptc/ptcfile.h"
#include "util/math.h"

namespace shl {

// Weight of point (pi, ni, ri) for a lookup at (P, N) with a filter radius:
//   reach   = ri + filterRadius; 0 when |pi - P| >= reach
//   spatial = (1 - (d / reach)^2)^2                  (smooth falloff with distance)
//   normal  = max(0, dot(N, ni)) for unit N, ni; 1 if either is zero
//   weight  = spatial * normal * max(ri^2, 1e-12)    (bigger disks cover more)
float PtcLookupWeight(const Vec3& P, const Vec3& N, float filterRadius, const Vec3& pi, const Vec3& ni, float ri);

struct PtcLookupResult {
  int contributors = 0;   // points with a non-zero weight
  bool fallback = false;  // none contributed: the nearest point's values were used
};

class PtcLookup {
 public:
  // The cloud must outlive the lookup and not change.
  explicit PtcLookup(const PtcCloud& cloud);
  ~PtcLookup();
  PtcLookup(const PtcLookup&) = delete;
  PtcLookup& operator=(const PtcLookup&) = delete;

  const PtcCloud& cloud() const { return cloud_; }

  // Weighted average of the given channels (indices into cloud.channels) at
  // P with normal N (N may be zero: no normal test). out receives the
  // channels' floats one after the other (sum of their sizes). With no point
  // in reach, out gets the nearest point's values (fallback = true); an empty
  // cloud gives zeros.
  PtcLookupResult Lookup(const Vec3& P, const Vec3& N, float filterRadius, std::span<const int> channels,
                         float* out) const;

  // Indices of the points within distance r of P (unordered).
  void PointsWithin(const Vec3& P, float r, std::vector<uint32_t>& indices) const;

 private:
  // The points in classes of radius, each within a factor of two (the last
  // takes every smaller one), a tree each: a point reaches P within its own
  // radius plus the filter's, so each class is searched as far as its
  // largest radius. One tree searched by the cloud's largest radius made a
  // lookup on a finely baked object next to coarse ground disks visit
  // thousands of points that cannot reach it.
  struct Tree;
  const PtcCloud& cloud_;
  std::vector<std::unique_ptr<Tree>> trees_;
  // Appends the indices of class tree's points within r of P.
  void Within(const Tree& tree, const Vec3& P, float r, std::vector<uint32_t>& indices) const;
};

}  // namespace shl
