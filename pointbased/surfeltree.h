// The disks of a point cloud (surfels: position, normal, area, radiosity) in
// an octree whose nodes summarise their disks as one cluster, as in
// Christensen's point-based approximate occlusion and colour bleeding
// (Pixar technical memo 08-01): a node keeps its disks' area-weighted
// centroid and the spherical harmonics (3 bands) of their projected area
// and of their radiosity-weighted projected area as functions of the
// direction they are seen from, so a far node is drawn as one disk of the
// right size and colour for every viewing direction.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ptc/ptcfile.h"
#include "util/error.h"
#include "util/math.h"

namespace shl::pointbased {

// 3 SH bands: enough for the clamped-cosine lobes of the disks' areas
// (their band-1 and band-2 parts carry almost all of the energy).
inline constexpr int kClusterCoeffs = 9;
using ClusterSh = std::array<float, kClusterCoeffs>;

struct Surfel {
  Vec3 position{0};
  Vec3 normal{0, 0, 1};  // unit (the side the surface faces)
  float area = 0;
  Vec3 radiosity{0};     // light leaving the front side (colour bleeding)
};

// Which sides of a disk block (occlusion's "hitsides").
enum class Sides { Both, Front, Back };

class SurfelTree {
 public:
  // What every lookup reads of a node comes first (one or two cache lines);
  // the spherical harmonics only when it is drawn as one cluster.
  struct Node {
    Vec3 lo{0}, hi{0};       // bound of the disks' centres
    Vec3 centroid{0};        // area-weighted
    float area = 0;          // sum of the disks' areas
    float maxRadius = 0;     // largest disk radius below this node
    float extent = 0;        // half the bound's diagonal plus maxRadius: a bounding sphere's radius
    // Where no disk's normal is perpendicular to w the projected areas are
    // exact and linear in w: sum a_i n_i . w. The normals lie within
    // coneCos (cosine of a half-angle; sinCone its sine) of
    // areaNormal / normalLength.
    Vec3 areaNormal{0};                // sum a_i n_i
    float normalLength = 0;            // |areaNormal|
    float coneCos = 1, sinCone = 0;
    uint32_t first = 0, count = 0;     // surfels (leaf) or children (inner node)
    bool leaf = true;
    std::array<Vec3, 3> powerNormal{};  // sum a_i B_i n_i per channel
    ClusterSh front{};       // SH of sum a_i max(0, n_i . w), w towards the viewer
    std::array<ClusterSh, 3> power{};  // the same weighted by each disk's radiosity
  };

  // At most this many disks per leaf.
  static constexpr uint32_t kLeafSize = 8;

  // Builds the tree (the surfels are reordered). Disks with a non-finite
  // position or normal, or a non-positive area, are left out.
  static SurfelTree Build(std::vector<Surfel> surfels);

  // The disks of a baked cloud: "_area" (float) for each disk's area (a
  // cloud without it uses pi radius^2), "_radiosity" (color) when present,
  // else black. *usedRadii is set when "_area" was missing.
  static Expected<SurfelTree> FromCloud(const PtcCloud& cloud, bool* usedRadii = nullptr);

  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<Surfel>& surfels() const { return surfels_; }
  bool empty() const { return surfels_.empty(); }

  // The node's projected area seen from direction w (unit, from the
  // cluster towards the viewer) for the given sides, and its radiosity-
  // weighted projected area (front sides only emit); both >= 0.
  // basisAtW: ClusterBasis(w) (the back side's values follow from it: Y_lm(-w)
  // = (-1)^l Y_lm(w)).
  // The exact forms are used when the normal cone does not reach
  // the plane perpendicular to w; basisAtW may then be null.
  static float ProjectedArea(const Node& node, const Vec3& w, const float* basisAtW, Sides sides);
  static Vec3 ProjectedPower(const Node& node, const Vec3& w, const float* basisAtW);
  // True when every disk of the node faces w or every disk faces away
  // (the exact forms apply).
  static bool OneSided(const Node& node, const Vec3& w);

 private:
  void BuildNode(uint32_t node, uint32_t first, uint32_t count, int depth);
  void Summarise(Node& node) const;
  std::vector<Node> nodes_;
  std::vector<Surfel> surfels_;
};

// The 9 SH values at a unit direction (shadeops/sh's basis).
void ClusterBasis(const Vec3& w, float* out);

}  // namespace shl::pointbased
