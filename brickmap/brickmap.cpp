// Brick map lookups.
//
// Coordinates: local = (P - origin) / size is in [0, 1)^3 inside the root
// cube; at level d there are R = 8 * 2^d voxels per axis, voxel i covering
// [i, i+1) / R with its sample at the centre (i + 0.5) / R.
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>

#include "brickmap/morton.h"
#include "brickmap/store.h"

namespace shl {

std::unique_ptr<BrickMap> MakeBrickMap(BrickMapInfo info, std::vector<Node> nodes, std::unique_ptr<BrickStore> store) {
  std::unique_ptr<BrickMap> map(new BrickMap());
  map->info_ = std::move(info);
  map->nodes_ = std::move(nodes);
  map->store_ = std::move(store);
  static std::atomic<uint64_t> nextId{1};
  map->id_ = nextId.fetch_add(1, std::memory_order_relaxed);
  return map;
}

BrickMap::BrickMap() = default;
BrickMap::~BrickMap() = default;

size_t BrickMap::CachedBytes() const { return store_->Bytes(); }

Status BrickMap::Verify() const {
  for (size_t i = 0; i < nodes_.size(); ++i) {
    auto b = store_->Source().Load(uint32_t(i));
    if (!b) return Error{b.message()};
  }
  return {};
}

namespace {

// Bricks touched by one lookup (at most 8), so each is found and pinned once.
struct BrickCacheLocal {
  struct Slot {
    glm::ivec3 coords;
    const Brick* brick;
    int reached;
  };
  Slot slots[8];
  std::shared_ptr<const Brick> pins[8];
  int used = 0;
};

inline glm::ivec3 FloorClamp(const DVec3& u, int64_t res) {
  glm::ivec3 v;
  for (int a = 0; a < 3; ++a) v[a] = int(std::clamp(std::floor(u[a]), 0.0, double(res - 1)));
  return v;
}

// Both lookup paths share these, so they give bit-identical answers.

// Trilinear weight of corner `off` (0/1 per axis) at fraction f.
[[gnu::always_inline]] inline float CornerWeight(const glm::ivec3& off, const DVec3& f) {
  return float((off.x ? f.x : 1 - f.x) * (off.y ? f.y : 1 - f.y) * (off.z ? f.z : 1 - f.z));
}

// How much a voxel with stored normal n (snorm int8) faces the unit vector nUnit.
[[gnu::always_inline]] inline float Agreement(const Vec3& nUnit, const std::array<int8_t, 4>& n) {
  return std::max((nUnit.x * n[0] + nUnit.y * n[1] + nUnit.z * n[2]) * (1.f / 127.f), 0.f);
}

// The corners of one trilinear lookup that hold data, in the order found,
// with their trilinear weights and those times the normal agreement.
struct Corners {
  const float* values[8];
  float weights[8];
  float normalWeights[8];
  int count = 0;

  [[gnu::always_inline]] void Add(const float* v, float weight, float normalWeight) {
    values[count] = v;
    weights[count] = weight;
    normalWeights[count] = normalWeight;
    ++count;
  }
  // A voxel record's corner: its normal agreement with nUnit reweights it.
  [[gnu::always_inline]] void AddVoxel(const Brick& brick, int rank, float weight, bool useNormals,
                                       const Vec3& nUnit) {
    Add(brick.Values(rank), weight, useNormals ? weight * Agreement(nUnit, brick.Normal(rank)) : 0.f);
  }
  // Weighted mean of the corners. Normal agreement only reweights; if no
  // voxel faces N, it is ignored.
  [[gnu::always_inline]] bool Blend(bool useNormals, int stride, float* out) const {
    const float* w = weights;
    float total = 0.f;
    for (int i = 0; i < count; ++i) total += weights[i];
    if (!(total > 0.f)) return false;
    if (useNormals) {
      float nTotal = 0.f;
      for (int i = 0; i < count; ++i) nTotal += normalWeights[i];
      if (nTotal > 1e-3f * total) {
        w = normalWeights;
        total = nTotal;
      }
    }
    const float inv = 1.f / total;
    for (int c = 0; c < stride; ++c) {
      float sum = 0.f;
      for (int i = 0; i < count; ++i) sum += w[i] * values[i][c];
      out[c] = sum * inv;
    }
    return true;
  }
};

// Brick::Rank with the bit count chosen at compile time: the hardware
// instruction inside functions built for it, the portable one elsewhere.
template <bool kHwPopcnt>
[[gnu::always_inline]] inline int RankOf(const Brick& b, int v) {
  const uint64_t w = b.mask[v >> 6];
  const int bit = v & 63;
  if (!((w >> bit) & 1)) return -1;
  const uint64_t below = w & ((uint64_t(1) << bit) - 1);
  if constexpr (kHwPopcnt)
    return b.prefix[v >> 6] + __builtin_popcountll(below);
  else
    return b.prefix[v >> 6] + Brick::PopCount(below);
}

// The deepest node on the path to brick b of a level (reached = its level),
// with the bit count of a child's index chosen as in RankOf.
template <bool kHwPopcnt>
[[gnu::always_inline]] inline uint32_t DescendTo(const Node* nodes, int level, const glm::ivec3& b, int& reached) {
  uint32_t n = 0;
  for (int k = 0; k < level; ++k) {
    const int shift = level - 1 - k;
    const int octant = ((b.x >> shift) & 1) | ((b.y >> shift) & 1) << 1 | ((b.z >> shift) & 1) << 2;
    const Node& node = nodes[n];
    if (!((node.childMask >> octant) & 1)) {
      reached = k;
      return n;
    }
    const unsigned below = node.childMask & ((1u << octant) - 1);
    if constexpr (kHwPopcnt)
      n = node.firstChild + uint32_t(__builtin_popcount(below));
    else
      n = uint32_t(node.Child(octant));
  }
  reached = level;
  return n;
}

// Where the bricks of this thread's recent lookups live: (map, level, brick
// coordinates) -> node and the deepest stored level on its path, plus the
// decoded brick for maps whose bricks stay resident. Direct-mapped by the low
// two bits of each brick coordinate and the level's parity, so the (up to 8)
// bricks of one trilinear lookup never evict each other and lerp's two levels
// keep their own slots. Coherent lookups (a renderer's grids) skip almost
// every descent. The octree of a map never changes and map ids are never
// reused, so a slot can only be stale by not matching. Plain members only:
// constant-initialised thread_locals need no guard on each access (glm
// vectors would make them dynamically initialised).
struct BrickSlot {
  uint64_t map = 0;
  int brick[3] = {0, 0, 0};
  int level = -1;
  int reached = 0;
  uint32_t node = 0;
  const Brick* resident = nullptr;  // set only for maps whose bricks stay resident
};
constexpr int kBrickSlots = 128;
thread_local BrickSlot tBrickSlots[kBrickSlots];

// The slot of brick or voxel (x, y, z) of a level, in tables of kBrickSlots:
// the 2x2x2 neighbours one lookup needs always differ.
inline int SlotIndex(int x, int y, int z, int level) {
  return (x & 3) | (y & 3) << 2 | (z & 3) << 4 | (level & 1) << 6;
}

template <bool kHwPopcnt>
[[gnu::always_inline]] inline BrickSlot& FindBrick(BrickSlot* slots, uint64_t map, const Node* nodes, int level,
                                                   const glm::ivec3& b) {
  BrickSlot& s = slots[SlotIndex(b.x, b.y, b.z, level)];
  if (s.map != map || s.level != level || s.brick[0] != b.x || s.brick[1] != b.y || s.brick[2] != b.z) {
    s.map = map;
    s.level = level;
    s.brick[0] = b.x, s.brick[1] = b.y, s.brick[2] = b.z;
    s.node = DescendTo<kHwPopcnt>(nodes, level, b, s.reached);
    s.resident = nullptr;
  }
  return s;
}

// The decoded brick of a slot (nullptr if it cannot be read): kept in the
// slot once read for resident maps; fetched from the LRU cache, and pinned by
// pin, on every use otherwise.
template <bool kResident>
[[gnu::always_inline]] inline const Brick* SlotBrick(BrickSlot& slot, const BrickStore& store,
                                                     std::shared_ptr<const Brick>& pin) {
  if constexpr (kResident) {
    if (!slot.resident) slot.resident = store.Get(slot.node, pin);
    return slot.resident;
  } else {
    return store.Get(slot.node, pin);
  }
}

// The level of the last filter radius of this thread (a renderer's lookups
// mostly share one): saves a log2 per lookup.
struct LevelMemo {
  uint64_t map = 0;
  float radius = 0.f;
  double level = 0.0;
};
thread_local LevelMemo tLevel;

// Stand-in values (see BrickMap::StandIn) of this thread's recent corners in
// pruned bricks: coherent lookups share most of their corners, and a
// stand-in is a whole trilinear lookup one level up. Direct-mapped like the
// brick slots, by the low two bits of the voxel coordinates and the level's
// parity, so the corners of one lookup never evict each other.
constexpr int kStandInFloats = 48;  // 16 RGB SH coefficients; wider maps compute every stand-in
struct StandInSlot {  // plain members, as BrickSlot
  uint64_t map = 0;
  int level = -1;
  int voxel[3] = {0, 0, 0};
  bool found = false;
  float values[kStandInFloats] = {};
};
thread_local StandInSlot tStandIns[kBrickSlots];

bool CpuHasPopcnt() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("popcnt") && __builtin_cpu_supports("sse4.1");
#else
  return false;
#endif
}
const bool kCpuHasPopcnt = CpuHasPopcnt();

}  // namespace

uint32_t BrickMap::Descend(int level, const glm::ivec3& b, int& reached) const {
  return DescendTo<false>(nodes_.data(), level, b, reached);
}

// Trilinear interpolation between the eight voxels of one brick whose lowest
// corner is base (local coordinates 0..6 in the brick), f the fractions.
template <bool kHwPopcnt>
[[gnu::always_inline]] inline bool SampleInsideBrick(const Brick& brick, const glm::ivec3& base, const DVec3& f,
                                                     bool useNormals, const Vec3& N, int stride, float* out) {
  static constexpr uint8_t kSpread[9] = {0, 1, 8, 9, 64, 65, 72, 73, 0};
  const int lx = base.x & 7, ly = base.y & 7, lz = base.z & 7;
  const int sx[2] = {kSpread[lx], kSpread[lx + 1]};
  const int sy[2] = {kSpread[ly] << 1, kSpread[ly + 1] << 1};
  const int sz[2] = {kSpread[lz] << 2, kSpread[lz + 1] << 2};
  const double wx[2] = {1 - f.x, f.x}, wy[2] = {1 - f.y, f.y}, wz[2] = {1 - f.z, f.z};
  const Vec3 nUnit = useNormals ? glm::normalize(N) : Vec3(0.f);
  Corners corners;
#pragma GCC unroll 8
  for (int corner = 0; corner < 8; ++corner) {
    const int ox = corner & 1, oy = (corner >> 1) & 1, oz = corner >> 2;
    const int rank = RankOf<kHwPopcnt>(brick, sx[ox] | sy[oy] | sz[oz]);
    if (rank >= 0) corners.AddVoxel(brick, rank, float(wx[ox] * wy[oy] * wz[oz]), useNormals, nUnit);
  }
  return corners.Blend(useNormals, stride, out);
}

// A trilinear lookup that finds the (1, 2, 4 or 8) bricks holding the
// corners through the per-thread brick slots, then ranks each corner
// directly. The rare cases (P outside every brick, stand-ins for maps wider
// than 32 floats) go to the reference path.
template <bool kHwPopcnt, bool kResident>
[[gnu::always_inline]] inline int BrickMap::SampleLevelFast(const DVec3& local, const Vec3& N, int d, float* out,
                                                            int& used) const {
  BrickSlot* const slots = tBrickSlots;
  const Node* const nodes = nodes_.data();
  int64_t res = int64_t(kBrickRes) << d;
  // Snap to the deepest stored level at P, as the reference path does; P's
  // brick there is one of the corner bricks.
  glm::ivec3 bp = FloorClamp(local * double(res), res) >> 3;
  BrickSlot* slotP = &FindBrick<kHwPopcnt>(slots, id_, nodes, d, bp);
  if (slotP->reached < d) {
    const int reached = slotP->reached;
    bp >>= (d - reached);
    d = reached;
    res = int64_t(kBrickRes) << d;
    slotP = &FindBrick<kHwPopcnt>(slots, id_, nodes, d, bp);
  }
  used = d;
  const DVec3 u = local * double(res) - 0.5;
  const DVec3 fl = glm::floor(u);
  const glm::ivec3 base(fl);
  const DVec3 f = u - fl;
  const glm::ivec3 b0 = base >> 3;
  const int bricksPerAxis = int(res >> 3);
  // Axes along which the two corners lie in different bricks; the bricks
  // needed are the subsets of these axes.
  const int cross = int((base.x & 7) == 7) | int((base.y & 7) == 7) << 1 | int((base.z & 7) == 7) << 2;
  const bool useNormals = info_.hasNormals && (N.x != 0.f || N.y != 0.f || N.z != 0.f);
  if (cross == 0 && base.x >= 0 && base.y >= 0 && base.z >= 0 && base.x + 1 < res && base.y + 1 < res &&
      base.z + 1 < res) {
    // The common case: all eight corners inside P's brick.
    std::shared_ptr<const Brick> pin;
    const Brick* brick = SlotBrick<kResident>(*slotP, *store_, pin);
    if (!brick) return 0;
    return SampleInsideBrick<kHwPopcnt>(*brick, base, f, useNormals, N, info_.stride, out) ? 1 : 0;
  }
  const Brick* bricks[8];
  int reachedK[8];
  // LRU bricks are pinned while used, one pin per brick; resident ones need
  // none (one unused pin serves them all).
  std::shared_ptr<const Brick> pins[kResident ? 1 : 8];
  bool any = false, standIns = false;
  int k = 0;
  do {
    const glm::ivec3 bc = b0 + glm::ivec3(k & 1, (k >> 1) & 1, k >> 2);
    if (bc.x < 0 || bc.y < 0 || bc.z < 0 || bc.x >= bricksPerAxis || bc.y >= bricksPerAxis || bc.z >= bricksPerAxis) {
      bricks[k] = nullptr;
    } else {
      BrickSlot& slot = bc == bp ? *slotP : FindBrick<kHwPopcnt>(slots, id_, nodes, d, bc);
      reachedK[k] = slot.reached;
      standIns |= slot.reached < d;
      bricks[k] = SlotBrick<kResident>(slot, *store_, pins[kResident ? 0 : k]);
      any = true;
    }
    k = (k - cross) & cross;  // next subset of cross
  } while (k != 0);
  // Stand-ins go to a scratch buffer on the stack; very wide maps take the
  // reference path there.
  constexpr int kStackFloats = 8 * 32;
  if (!any || (standIns && 8 * info_.stride > kStackFloats)) return -1;
  float scratch[kStackFloats];

  const Vec3 nUnit = useNormals ? glm::normalize(N) : Vec3(0.f);
  // Per axis a and corner offset o: inside the level, which brick (0/1
  // along a), the axis' bits of the local Morton index, the linear weight.
  static constexpr uint8_t kSpread[8] = {0, 1, 8, 9, 64, 65, 72, 73};
  bool inside[3][2];
  int brickBit[3][2], spread[3][2];
  double axisWeight[3][2];
  for (int a = 0; a < 3; ++a) {
    const int c = base[a], low = c & 7;
    inside[a][0] = c >= 0 && c < res;
    inside[a][1] = c + 1 >= 0 && c + 1 < res;
    brickBit[a][0] = 0;
    brickBit[a][1] = int(low == 7) << a;
    spread[a][0] = kSpread[low] << a;
    spread[a][1] = kSpread[(low + 1) & 7] << a;
    axisWeight[a][0] = 1 - f[a];
    axisWeight[a][1] = f[a];
  }
  Corners corners;
  // Corners in the reference path's order (x fastest), so sums round alike.
#pragma GCC unroll 8
  for (int corner = 0; corner < 8; ++corner) {
    const int ox = corner & 1, oy = (corner >> 1) & 1, oz = corner >> 2;
    if (!(inside[0][ox] && inside[1][oy] && inside[2][oz])) continue;
    const int kb = brickBit[0][ox] | brickBit[1][oy] | brickBit[2][oz];
    const Brick* brick = bricks[kb];
    if (!brick) continue;
    const float w = float(axisWeight[0][ox] * axisWeight[1][oy] * axisWeight[2][oz]);
    if (reachedK[kb] < d) [[unlikely]] {
      // The brick holding this corner was pruned because the level above
      // reproduces it: stand in that level's value at the corner.
      float* sub = scratch + size_t(corners.count) * info_.stride;
      if (StandIn(base + glm::ivec3(ox, oy, oz), d, reachedK[kb], sub)) corners.Add(sub, w, w);
      continue;
    }
    const int rank = RankOf<kHwPopcnt>(*brick, spread[0][ox] | spread[1][oy] | spread[2][oz]);
    if (rank >= 0) corners.AddVoxel(*brick, rank, w, useNormals, nUnit);
  }
  return corners.Blend(useNormals, info_.stride, out) ? 1 : 0;
}

#if defined(__x86_64__) || defined(__i386__)
__attribute__((target("popcnt,sse4.1")))
#endif
int BrickMap::SampleLevelFastHw(const DVec3& local, const Vec3& N, int level, float* out, int& used) const {
  return store_->Resident() ? SampleLevelFast<true, true>(local, N, level, out, used)
                            : SampleLevelFast<true, false>(local, N, level, out, used);
}

int BrickMap::SampleLevelFastSw(const DVec3& local, const Vec3& N, int level, float* out, int& used) const {
  return store_->Resident() ? SampleLevelFast<false, true>(local, N, level, out, used)
                            : SampleLevelFast<false, false>(local, N, level, out, used);
}

bool BrickMap::StandIn(const glm::ivec3& voxel, int level, int reached, float* out) const {
  const int stride = info_.stride;
  auto compute = [&] {
    const DVec3 centre = (DVec3(voxel) + 0.5) / double(int64_t(kBrickRes) << level);
    int used;
    return SampleLevel(centre, Vec3(0.f), reached, out, used);
  };
  // The reference path computes every stand-in, so the cache is checked
  // against it by the path-equality tests.
  if (stride > kStandInFloats || path_ == LookupPath::Reference) return compute();
  StandInSlot& slot = tStandIns[SlotIndex(voxel.x, voxel.y, voxel.z, level)];
  if (slot.map != id_ || slot.level != level || slot.voxel[0] != voxel.x || slot.voxel[1] != voxel.y ||
      slot.voxel[2] != voxel.z) {
    // Computing may itself use slots (stand-ins further up, even this one),
    // so the slot is written only afterwards.
    const bool found = compute();
    slot.map = id_;
    slot.level = level;
    slot.voxel[0] = voxel.x, slot.voxel[1] = voxel.y, slot.voxel[2] = voxel.z;
    slot.found = found;
    std::memcpy(slot.values, out, sizeof(float) * stride);
    return found;
  }
  std::memcpy(out, slot.values, sizeof(float) * stride);
  return slot.found;
}

bool BrickMap::SampleLevel(const DVec3& local, const Vec3& N, int level, float* out, int& used) const {
  const int stride = info_.stride;
  // Far outside the cube no corner can hold data (and voxel coordinates
  // would overflow an int).
  used = 0;
  for (int a = 0; a < 3; ++a)
    if (!(local[a] > -0.5 && local[a] < 1.5)) return false;
  if (path_ != LookupPath::Reference) {
    const int fast = kCpuHasPopcnt && path_ == LookupPath::Fast ? SampleLevelFastHw(local, N, level, out, used)
                                                                : SampleLevelFastSw(local, N, level, out, used);
    if (fast >= 0) return fast == 1;
  }
  int d = level;
  int64_t res = int64_t(kBrickRes) << d;
  BrickCacheLocal cache;
  {
    // Snap to the deepest stored level around P: below it the lookup would
    // only see coarser stand-ins for every corner.
    const glm::ivec3 bp = FloorClamp(local * double(res), res) >> 3;
    int reached;
    const uint32_t node = Descend(d, bp, reached);
    if (reached < d) {
      d = reached;
      res = int64_t(kBrickRes) << d;
    } else {
      BrickCacheLocal::Slot& s = cache.slots[cache.used];
      s = {bp, store_->Get(node, cache.pins[cache.used]), reached};
      ++cache.used;
    }
  }
  used = d;
  const DVec3 u = local * double(res) - 0.5;
  const DVec3 fl = glm::floor(u);
  const glm::ivec3 base(fl);
  const DVec3 f = u - fl;

  // Stand-in values for corners in pruned bricks (rare: only at the edges
  // of pruned regions).
  constexpr int kStackFloats = 8 * 32;
  float scratchStack[kStackFloats];
  std::vector<float> scratchHeap;
  float* scratch = scratchStack;
  if (8 * stride > kStackFloats) {
    scratchHeap.resize(size_t(8) * stride);
    scratch = scratchHeap.data();
  }
  Corners corners;
  const bool useNormals = info_.hasNormals && (N.x != 0.f || N.y != 0.f || N.z != 0.f);
  const Vec3 nUnit = useNormals ? glm::normalize(N) : Vec3(0.f);
  for (int corner = 0; corner < 8; ++corner) {
    const glm::ivec3 off(corner & 1, (corner >> 1) & 1, corner >> 2);
    const glm::ivec3 c = base + off;
    if (c.x < 0 || c.y < 0 || c.z < 0 || c.x >= res || c.y >= res || c.z >= res) continue;
    const float w = CornerWeight(off, f);
    const glm::ivec3 bc = c >> 3;
    const BrickCacheLocal::Slot* slot = nullptr;
    for (int i = 0; i < cache.used; ++i)
      if (cache.slots[i].coords == bc) {
        slot = &cache.slots[i];
        break;
      }
    if (!slot) {
      int reached;
      const uint32_t node = Descend(d, bc, reached);
      BrickCacheLocal::Slot& s = cache.slots[cache.used];
      s = {bc, store_->Get(node, cache.pins[cache.used]), reached};
      slot = &s;
      ++cache.used;
    }
    if (!slot->brick) continue;
    if (slot->reached < d) {
      // The brick holding this corner was pruned because the level above
      // reproduces it (trilinearly, within maxerror): stand in that value.
      float* sub = scratch + size_t(corners.count) * stride;
      if (StandIn(c, d, slot->reached, sub)) corners.Add(sub, w, w);
      continue;
    }
    const int rank = slot->brick->Rank(morton::Local(c.x & 7, c.y & 7, c.z & 7));
    if (rank >= 0) corners.AddVoxel(*slot->brick, rank, w, useNormals, nUnit);
  }
  return corners.Blend(useNormals, stride, out);
}

bool BrickMap::SampleWithFallback(const DVec3& local, const Vec3& N, int level, float* out, int* levelUsed) const {
  int d = std::clamp(level, 0, info_.levels - 1);
  while (d >= 0) {
    int used;
    if (SampleLevel(local, N, d, out, used)) {
      if (levelUsed) *levelUsed = used;
      return true;
    }
    d = used - 1;
  }
  std::fill(out, out + info_.stride, 0.f);
  return false;
}

bool BrickMap::Finest(const DVec3& local, float* out) const {
  const int stride = info_.stride;
  std::fill(out, out + stride, 0.f);
  for (int a = 0; a < 3; ++a)
    if (!(local[a] >= 0.0 && local[a] <= 1.0)) return false;
  bool found = false;
  uint32_t n = 0;
  std::shared_ptr<const Brick> pin;
  for (int k = 0; k < info_.levels; ++k) {
    const int64_t res = int64_t(kBrickRes) << k;
    const glm::ivec3 v = FloorClamp(local * double(res), res);
    const Brick* b = store_->Get(n, pin);
    if (!b) break;
    const int rank = b->Rank(morton::Local(v.x & 7, v.y & 7, v.z & 7));
    if (rank < 0) break;  // empty here means empty at every finer level
    std::memcpy(out, b->Values(rank), sizeof(float) * stride);
    found = true;
    if (k + 1 == info_.levels) break;
    const glm::ivec3 bc = FloorClamp(local * double(res * 2), res * 2) >> 3;
    const int child = nodes_[n].Child((bc.x & 1) | (bc.y & 1) << 1 | (bc.z & 1) << 2);
    if (child < 0) break;
    n = uint32_t(child);
  }
  return found;
}

bool BrickMap::LookupLevel(const Vec3& P, const Vec3& N, int level, float* out) const {
  const DVec3 local = Local(P);
  if (!IsFinite(local)) {
    std::fill(out, out + info_.stride, 0.f);
    return false;
  }
  return SampleWithFallback(local, N, level, out);
}

bool BrickMap::Lookup(const Vec3& P, const Vec3& N, float filterRadius, bool lerp, float* out) const {
  const int stride = info_.stride;
  const DVec3 local = Local(P);
  if (!IsFinite(local) || !std::isfinite(filterRadius)) {
    std::fill(out, out + stride, 0.f);
    return false;
  }
  if (filterRadius <= 0.f) return Finest(local, out);
  // The level whose voxel edge equals the filter's diameter.
  LevelMemo& memo = tLevel;
  if (memo.map != id_ || memo.radius != filterRadius) {
    memo.map = id_;
    memo.radius = filterRadius;
    memo.level = std::log2(info_.VoxelSize(0) / (2.0 * double(filterRadius)));
  }
  const double level = memo.level;
  const int maxLevel = info_.levels - 1;
  if (!lerp || level <= 0.0 || level >= maxLevel) {
    const int d = int(std::clamp(std::floor(level + 0.5), 0.0, double(maxLevel)));
    return SampleWithFallback(local, N, d, out);
  }
  const int d0 = int(std::floor(level));
  const float t = float(level - d0);
  int used;
  if (!SampleWithFallback(local, N, d0 + 1, out, &used)) return false;
  // Where the finer level had to fall back to d0 or above, the coarser
  // lookup would retrace the same steps to the same value (and blending a
  // value with itself only adds rounding): common in pruned regions.
  if (used <= d0) return true;
  constexpr int kStack = 64;
  float coarseStack[kStack];
  std::vector<float> coarseHeap;
  float* coarse = coarseStack;
  if (stride > kStack) {
    coarseHeap.resize(stride);
    coarse = coarseHeap.data();
  }
  if (!SampleWithFallback(local, N, d0, coarse)) return true;
  for (int c = 0; c < stride; ++c) out[c] = (1.f - t) * coarse[c] + t * out[c];
  return true;
}

bool BrickMap::FindVoxel(const DVec3& P, int level, VoxelHit& hit, float* values) const {
  const DVec3 local = (P - info_.origin) / info_.size;
  for (int a = 0; a < 3; ++a)
    if (!(local[a] >= 0.0 && local[a] <= 1.0)) return false;
  level = std::clamp(level, 0, info_.levels - 1);
  uint32_t n = 0;
  std::shared_ptr<const Brick> pin;
  for (int k = 0;; ++k) {
    const int64_t res = int64_t(kBrickRes) << k;
    const glm::ivec3 v = FloorClamp(local * double(res), res);
    hit.voxelLevel = k;
    hit.voxel = v;
    const Brick* b = store_->Get(n, pin);
    const int rank = b ? b->Rank(morton::Local(v.x & 7, v.y & 7, v.z & 7)) : -1;
    if (rank < 0) {
      hit.occupied = false;
      return true;
    }
    int child = -1;
    if (k < level) {
      const glm::ivec3 bc = FloorClamp(local * double(res * 2), res * 2) >> 3;
      child = nodes_[n].Child((bc.x & 1) | (bc.y & 1) << 1 | (bc.z & 1) << 2);
    }
    if (child < 0) {
      hit.occupied = true;
      if (values) std::memcpy(values, b->Values(rank), sizeof(float) * info_.stride);
      return true;
    }
    n = uint32_t(child);
  }
}

}  // namespace shl
