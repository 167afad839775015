// Point-based ambient occlusion and colour bleeding (Christensen, "Point-
// based approximate color bleeding", Pixar technical memo 08-01; PRMan's
// and Aqsis' occlusion(..., "pointbased", 1) and indirectdiffuse(...,
// "pointbased", 1)): instead of tracing rays, each shading point draws the
// baked disks of the scene (a point cloud of "_area" and "_radiosity") into
// a small cube raster (raster.h): far groups of disks as one cluster disk
// of their octree node (surfeltree.h), near disks one by one, nearest
// first; the occlusion is the cosine-weighted covered part of the raster's
// hemisphere and the indirect diffuse light the cosine-weighted colour.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pointbased/raster.h"
#include "pointbased/surfeltree.h"

namespace shl::pointbased {

struct PointBasedOptions {
  // A node seen under a smaller solid angle than this (steradians) is drawn
  // as one cluster; smaller is more accurate and slower ("maxsolidangle").
  float maxSolidAngle = 0.05f;
  float coneAngle = kPiF / 2;  // half-angle around N ("coneangle")
  float maxDist = std::numeric_limits<float>::infinity();  // disks further away are left out ("maxdist")
  float bias = 0;              // the point moves this far along N first ("bias")
  Sides sides = Sides::Both;   // which sides of the disks block ("hitsides")
  Vec3 environment{0};         // the colour where no disk covers ("environmentcolor")
  int resolution = 12;         // pixels across a face of the cube raster
};

struct PointBasedResult {
  float occlusion = 0;  // 0 unoccluded .. 1 fully occluded
  Vec3 indirect{0};     // cosine-weighted mean radiosity of what the point sees
};

// Counts of one shader's work (for statistics and tests).
struct PointBasedCounts {
  uint64_t points = 0, disks = 0, clusters = 0;
  uint64_t nodes = 0;  // octree nodes looked at (a group's shared ones once)
};

// Shades points one at a time; keeps its raster between points. One per
// thread (not thread safe); the tree is shared read-only.
class PointBasedShader {
 public:
  explicit PointBasedShader(const PointBasedOptions& options);
  // P and N in the cloud's space; N need not be unit length (a zero or
  // non-finite N gives an unoccluded point).
  PointBasedResult Shade(const SurfelTree& tree, const Vec3& P, const Vec3& N);
  // The same for n points (a grid's), out[i] for P[i], N[i]: points near
  // each other (groups of up to kGroupSize in Morton order) share the walk
  // of the octree's far part. A node is one cluster for the whole group
  // when every point of it would draw it as one (its bounding sphere and
  // projected area small seen from the group's nearest possible point) and
  // the group is small next to its distance; its projected area and colour
  // are evaluated once, from the group's centre, while its circle's place
  // and size on each point's raster are the point's own. What is near is
  // walked per point as Shade does, so each point draws the same disks and
  // clusters as Shade and the results differ by little.
  void ShadeMany(const SurfelTree& tree, const Vec3* P, const Vec3* N, size_t n, PointBasedResult* out);
  static constexpr size_t kGroupSize = 16;
  const PointBasedCounts& counts() const { return counts_; }

 private:
  struct Drawn {
    float distance;
    Vec3 direction;  // unit, from the point
    float radius;    // angular radius
    Vec3 colour;
    float size;      // the disk's radius or the cluster's extent
  };
  // Draws the nodes under `start` (the root when empty) as seen from P.
  void Collect(const SurfelTree& tree, const Vec3& P, const Vec3& N, const std::vector<uint32_t>& start);
  // A group's far cluster: its circle's place and size are each point's own.
  struct FarCluster {
    Vec3 centroid;
    float reach;  // radius of a disk of its projected area (seen from the group)
    Vec3 colour;
    float size;
  };
  // Whether the node is one cluster for every point within `spread` of
  // `from` (Drawn: appended to drawn_, or far_ for a group), for some (a
  // group's frontier) or for none (its children are looked at).
  enum class Fit { Drawn, Some, None };
  Fit AddCluster(const SurfelTree::Node& node, float extent, const Vec3& from, float spread);
  // The far clusters of a group into far_, the nodes left for each point into frontier_.
  void CollectFar(const SurfelTree& tree, const Vec3* P, const Vec3* N, size_t n, const Vec3& centre, float spread);
  // drawn_ into the raster, nearest first.
  void Draw(CubeRaster& raster);
  PointBasedResult ShadeOne(const SurfelTree& tree, const Vec3& from, const Vec3& N, bool shared);
  PointBasedOptions options_;
  CubeRaster raster_;
  std::vector<FarCluster> far_;
  std::vector<uint32_t> frontier_;
  std::vector<uint32_t> groupOrder_;
  std::vector<std::pair<uint64_t, uint32_t>> keys_;  // (Morton key, index)
  std::vector<Vec3> groupP_, groupN_;
  std::vector<Drawn> drawn_;
  std::vector<std::pair<float, uint32_t>> order_;  // (distance, index in drawn_), sorted
  std::vector<std::pair<float, uint32_t>> orderScratch_;
  std::vector<uint32_t> stack_;
  PointBasedCounts counts_;
};

// The tree of a baked cloud file, read once per version of the file (path,
// modification time and size) and shared by every caller; thread safe. A
// file that cannot be read (missing, damaged, "_area" of the wrong type)
// gives null and one warning per file version through util/error.h.
std::shared_ptr<const SurfelTree> OpenSurfelCloud(const std::string& path);
// Forgets the clouds read so far.
void ForgetSurfelClouds();

}  // namespace shl::pointbased
