// Brick maps: an adaptive sparse octree with an 8x8x8 voxel brick at every
// node, each level a coarser version of the one below (a 3D MIP map), built
// from point clouds and looked up like RenderMan's texture3d().
//
//   std::vector<PointSet> clouds = ...;          // positions, normals, radii, channels
//   auto data = BuildBrickMap(clouds, {});       // Expected<BrickMapData>
//   Status s = WriteBrickMap("out.bkm", *data);  // atomic, see docs/brickmap.md
//   auto map = BrickMap::Open("out.bkm", {.cacheMB = 256});
//   float value[1];
//   (*map)->Lookup(P, N, filterRadius, /*lerp=*/true, value);
//
// Bricks of an opened file are read on demand into a cache of bounded size
// shared by all threads; lookups are thread safe and give the same answers
// whatever the cache size.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <span>
#include <string_view>
#include <string>
#include <vector>

#include "util/error.h"
#include "util/math.h"

namespace shl {

// The point cloud variable types (sizes in floats: 1, 3, 3, 3, 3, 16).
enum class ChannelType : uint8_t { Float = 0, Color = 1, Point = 2, Vector = 3, Normal = 4, Matrix = 5 };
int ChannelTypeSize(ChannelType t);
const char* ChannelTypeName(ChannelType t);
// "float", "color", ... -> type; false if unknown.
bool ParseChannelType(std::string_view name, ChannelType& t);

struct Channel {
  std::string name;
  ChannelType type = ChannelType::Float;
  bool operator==(const Channel&) const = default;
};

// The in-memory input of a build: what a point cloud holds. data has
// Stride() floats per point, channels in order.
struct PointSet {
  std::string name;  // used in error messages (usually the file name)
  std::vector<Channel> channels;
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;  // may be zero vectors (no orientation)
  std::vector<float> radii;
  std::vector<float> data;

  int Stride() const;
  size_t Size() const { return positions.size(); }
};

struct BuildOptions {
  // Largest error (relative to the largest magnitude of each channel) a brick
  // may have when it is replaced by the level above it.
  float maxError = 0.004f;
  // Deepest level (root = 0). At most kMaxDepth.
  int maxDepth = 15;
  // Scales point radii before choosing the level a point lands in.
  float radiusScale = 1.f;
  // Leave out per-voxel normals (the map is then only a 3D texture).
  bool omitGeometry = false;
  // The root cube: by default the bounding cube of all positions. Given
  // bounds (min, max) fix it to the cube [min, min + max extent]; points
  // outside are an error. Maps built with the same bounds share voxel grids.
  std::optional<std::pair<DVec3, DVec3>> bounds;
  // Called with a stage name and a fraction in [0, 1]; may be empty.
  std::function<void(const char* stage, double fraction)> progress;
};
inline constexpr int kMaxDepth = 18;
inline constexpr int kBrickRes = 8;
inline constexpr int kBrickVoxels = kBrickRes * kBrickRes * kBrickRes;

// One brick: a 512-bit occupancy mask over its voxels (bit = local Morton
// index, x in the lowest bit) and one record per occupied voxel, in mask
// order: the stride channel floats, then (unless geometry is omitted) one
// 4-byte slot with the voxel's mean normal as 3 x int8 (snorm, /127) + 0.
// Keeping a voxel's values and normal together costs one cache miss, not two.
struct Brick {
  uint64_t mask[8] = {};
  uint16_t prefix[8] = {};  // occupied voxels in the words before word i
  uint32_t count = 0;
  uint32_t record = 0;  // floats per voxel record (stride, +1 with normals)
  std::vector<float> records;

  // Index of local voxel v (0..511) among the occupied ones, -1 if empty.
  int Rank(int v) const {
    const uint64_t w = mask[v >> 6];
    const int b = v & 63;
    if (!((w >> b) & 1)) return -1;
    return prefix[v >> 6] + PopCount(w & ((uint64_t(1) << b) - 1));
  }
  // Inline bit count: without -mpopcnt the builtin is a libgcc call, which
  // showed up in lookup profiles.
  static int PopCount(uint64_t x) {
#ifdef __POPCNT__
    return __builtin_popcountll(x);
#else
    x = x - ((x >> 1) & 0x5555555555555555ULL);
    x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
    x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0fULL;
    return int((x * 0x0101010101010101ULL) >> 56);
#endif
  }
  const float* Values(int rank) const { return &records[size_t(rank) * record]; }
  float* Values(int rank) { return &records[size_t(rank) * record]; }
  // The normal slot (valid only for maps with geometry), copied in and out
  // with memcpy (no aliasing of the float storage).
  std::array<int8_t, 4> Normal(int rank) const {
    std::array<int8_t, 4> n;
    std::memcpy(n.data(), &records[size_t(rank) * record + record - 1], 4);
    return n;
  }
  void SetNormal(int rank, const std::array<int8_t, 4>& n) {
    std::memcpy(&records[size_t(rank) * record + record - 1], n.data(), 4);
  }
  void FinishMask();  // computes prefix and count from mask
  size_t MemoryBytes() const { return sizeof(Brick) + records.size() * 4; }
};

// An octree node in breadth-first order: the children of a node are
// contiguous, in octant order (octant = x | y<<1 | z<<2), starting at firstChild.
struct Node {
  uint32_t firstChild = 0;
  uint8_t childMask = 0;
  uint8_t level = 0;
  int Child(int octant) const {
    if (!((childMask >> octant) & 1)) return -1;
    static constexpr uint8_t kBits[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};
    const unsigned below = childMask & ((1u << octant) - 1);
    return int(firstChild) + kBits[below & 15] + kBits[below >> 4];
  }
};

// What describes a map apart from its bricks.
struct BrickMapInfo {
  std::vector<Channel> channels;
  int stride = 0;
  bool hasNormals = true;
  DVec3 origin{0.0};  // the root cube: [origin, origin + size]^3
  double size = 1.0;
  int levels = 0;
  float maxError = 0.f;
  float radiusScale = 1.f;
  std::vector<uint64_t> bricksPerLevel;
  std::vector<uint64_t> voxelsPerLevel;
  uint64_t fileSize = 0;  // 0 for maps that were never written

  // Edge length of one voxel at a level.
  double VoxelSize(int level) const { return size / (kBrickRes * double(uint64_t(1) << level)); }
  // Index of the first float of a channel in a voxel's values, -1 if absent.
  int ChannelOffset(std::string_view name) const;
};

// A built map, entirely in memory.
struct BrickMapData {
  BrickMapInfo info;
  std::vector<Node> nodes;
  std::vector<std::shared_ptr<const Brick>> bricks;  // one per node
};

[[nodiscard]] Expected<BrickMapData> BuildBrickMap(std::span<const PointSet> clouds,
                                                   const BuildOptions& options);
[[nodiscard]] Status WriteBrickMap(const std::string& path, const BrickMapData& map);

class BrickSource;
class BrickStore;
class BrickMap;
// Internal: assembles a map (used by the readers).
std::unique_ptr<BrickMap> MakeBrickMap(BrickMapInfo info, std::vector<Node> nodes, std::unique_ptr<BrickStore> store);

struct OpenOptions {
  // Bound on the memory held by decoded bricks (MB). A map whose bricks fit
  // is kept resident once read; a larger one is served by an LRU cache.
  double cacheMB = 512;
  // Read and verify every brick while opening (errors come back from Open).
  bool loadAll = false;
};

class BrickMap {
 public:
  static Expected<std::unique_ptr<BrickMap>> Open(const std::string& path, const OpenOptions& options = {});
  // Parses a .bkm image held in memory (name is used in messages).
  static Expected<std::unique_ptr<BrickMap>> OpenMemory(std::vector<uint8_t> bytes, const std::string& name,
                                                        const OpenOptions& options = {});
  // Serves lookups from a map built in memory.
  static std::unique_ptr<BrickMap> FromData(BrickMapData data);
  ~BrickMap();

  const BrickMapInfo& Info() const { return info_; }
  const std::vector<Node>& Nodes() const { return nodes_; }

  // texture3d-style filtered lookup. filterRadius > 0 picks the level whose
  // voxel size is 2*filterRadius (trilinear within it, blended with the next
  // level when lerp); 0 returns the finest voxel containing P. Missing data
  // falls back to coarser levels; voxels are weighted by how well their
  // normal agrees with N (N = 0 disables that). Writes Info().stride floats
  // to out (zeros and false when the map has no data near P).
  bool Lookup(const Vec3& P, const Vec3& N, float filterRadius, bool lerp, float* out) const;
  // Trilinear lookup at one level (with the same fallback).
  bool LookupLevel(const Vec3& P, const Vec3& N, int level, float* out) const;

  // The voxel a level shows at P: the deepest stored level <= level at P.
  // Returns false outside the cube. found/occupied tell what is there;
  // voxelLevel and voxel (integer coordinates at voxelLevel) name it.
  struct VoxelHit {
    bool occupied = false;
    int voxelLevel = 0;
    glm::ivec3 voxel{0};
  };
  bool FindVoxel(const DVec3& P, int level, VoxelHit& hit, float* values) const;

  // Lookups normally take a fast path (the bricks around P found once, a
  // per-thread memo of the last brick, hardware popcount where the CPU has
  // it) whose answers are bit-identical to the reference path; tests and
  // benchmarks switch paths to compare. Not thread safe: set it before
  // lookups start.
  enum class LookupPath : uint8_t { Fast, FastPortable /* no popcount instruction */, Reference };
  void SetLookupPath(LookupPath path) { path_ = path; }

  // Reads every brick and checks it (CRC, sizes, finite values).
  Status Verify() const;
  // Bytes of decoded bricks held right now.
  size_t CachedBytes() const;

 private:
  friend std::unique_ptr<BrickMap> MakeBrickMap(BrickMapInfo, std::vector<Node>, std::unique_ptr<BrickStore>);
  BrickMap();
  // Deepest node on the path to brick b of a level; reached = its level.
  uint32_t Descend(int level, const glm::ivec3& b, int& reached) const;
  // Trilinear at one level (snapped to the deepest stored level at P);
  // false if no voxel around P has data. used = the level sampled.
  bool SampleLevel(const DVec3& local, const Vec3& N, int level, float* out, int& used) const;
  // The fast path of SampleLevel: 1/0 = found/nothing there, -1 = not
  // handled (then the reference path answers); used = the level sampled.
  template <bool kHwPopcnt, bool kResident>
  int SampleLevelFast(const DVec3& local, const Vec3& N, int level, float* out, int& used) const;
  int SampleLevelFastHw(const DVec3& local, const Vec3& N, int level, float* out, int& used) const;
  int SampleLevelFastSw(const DVec3& local, const Vec3& N, int level, float* out, int& used) const;
  // The value a corner (voxel of a level) whose brick was pruned stands in
  // with: the plain trilinear value (no normal weighting) of the level
  // `reached` above at the voxel's centre, which is what the pruning test
  // bounded by maxerror. Independent of N, so threads cache recent ones.
  bool StandIn(const glm::ivec3& voxel, int level, int reached, float* out) const;
  // Trilinear at level, else at the next coarser level with data; levelUsed
  // (if given) receives the level that answered.
  bool SampleWithFallback(const DVec3& local, const Vec3& N, int level, float* out, int* levelUsed = nullptr) const;
  bool Finest(const DVec3& local, float* out) const;
  DVec3 Local(const Vec3& P) const { return (DVec3(P) - info_.origin) / info_.size; }

  BrickMapInfo info_;
  std::vector<Node> nodes_;
  std::unique_ptr<BrickStore> store_;
  LookupPath path_ = LookupPath::Fast;
  uint64_t id_ = 0;  // unique per map opened in this process (keys per-thread memos)
};

}  // namespace shl
