// Building a brick map from point clouds.
//
// 1. Every point lands in the level whose voxels match its diameter
//    (radius * radiusScale) and is splatted (box filter, weight = radius^2,
//    i.e. its area) into the voxel containing it there and into the voxels
//    containing it at every coarser level. Levels are built bottom-up from
//    Morton-sorted voxel lists: a level is its own points merged with the
//    level below coarsened by one (code >> 3), so each voxel is exactly the
//    weighted average of the finer voxels and points inside it (a 3D MIP map).
// 2. Bricks are pruned bottom-up: a brick without children is dropped when the
//    level above reproduces all its voxels (trilinearly, as a lookup would)
//    within maxError of each channel's largest magnitude. The error a dropped
//    brick leaves is carried to its parent, so errors never add up beyond
//    maxError along a chain of dropped bricks.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include <tbb/parallel_sort.h>

#include "brickmap/brickmap.h"
#include "brickmap/format.h"
#include "brickmap/morton.h"
#include "util/parallel.h"

namespace shl {

namespace {

std::string PointWhere(const PointSet& cloud, size_t i) {
  return (cloud.name.empty() ? std::string("point cloud") : cloud.name) + ": point " + std::to_string(i);
}

// Voxels of one level, sorted by Morton code, with their weighted moments.
struct Level {
  std::vector<uint64_t> keys;
  std::vector<double> weight;
  std::vector<double> sums;  // stride per voxel
  std::vector<double> nsum;  // 3 per voxel
  // Bricks: runs of voxels sharing key >> 9.
  std::vector<uint64_t> brickKeys;
  std::vector<uint32_t> brickBegin;  // brickKeys.size() + 1 entries

  void Append(uint64_t key, double w, const double* s, const double* n, int stride) {
    if (!keys.empty() && keys.back() == key) {
      weight.back() += w;
      double* dst = &sums[sums.size() - stride];
      for (int j = 0; j < stride; ++j) dst[j] += s[j];
      double* nd = &nsum[nsum.size() - 3];
      for (int j = 0; j < 3; ++j) nd[j] += n[j];
      return;
    }
    keys.push_back(key);
    weight.push_back(w);
    sums.insert(sums.end(), s, s + stride);
    nsum.insert(nsum.end(), n, n + 3);
  }
  void FindBricks() {
    brickKeys.clear();
    brickBegin.clear();
    for (size_t i = 0; i < keys.size(); ++i) {
      const uint64_t b = keys[i] >> 9;
      if (brickKeys.empty() || brickKeys.back() != b) {
        brickKeys.push_back(b);
        brickBegin.push_back(uint32_t(i));
      }
    }
    brickBegin.push_back(uint32_t(keys.size()));
  }
  void Free() { *this = Level{}; }
};

// "%g": 0, 1e-09, -inf, nan (std::to_string prints 0.000000 for tiny radii).
std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// "channel 'Cs' component 2" for float j of a point's data.
std::string ComponentName(const std::vector<Channel>& channels, int j) {
  for (const Channel& c : channels) {
    const int k = ChannelTypeSize(c.type);
    if (j < k) return "channel '" + c.name + "'" + (k > 1 ? " component " + std::to_string(j) : std::string());
    j -= k;
  }
  return "channel value " + std::to_string(j);
}

// Finds voxels of one level near each other: the voxel runs of the (at most
// 8) bricks asked about are looked up once, then a voxel is a search within
// its brick's run. Same answers as a binary search over the whole level.
constexpr int64_t kNotSearched = -2;

class ParentRuns {
 public:
  explicit ParentRuns(const Level& level) : level_(level) {}
  int64_t Find(uint32_t x, uint32_t y, uint32_t z) {
    const uint64_t brick = morton::Encode(x >> 3, y >> 3, z >> 3);
    const Run& r = RunOf(brick);
    const uint64_t key = brick << 9 | uint64_t(morton::Local(int(x & 7), int(y & 7), int(z & 7)));
    const auto first = level_.keys.begin() + r.begin, last = level_.keys.begin() + r.end;
    const auto it = std::lower_bound(first, last, key);
    return it != last && *it == key ? int64_t(it - level_.keys.begin()) : -1;
  }

 private:
  struct Run {
    uint64_t brick;
    uint32_t begin, end;  // empty if the level has no such brick
  };
  const Run& RunOf(uint64_t brick) {
    for (int i = 0; i < count_; ++i)
      if (runs_[i].brick == brick) return runs_[i];
    Run r{brick, 0, 0};
    const auto& keys = level_.brickKeys;
    const auto it = std::lower_bound(keys.begin(), keys.end(), brick);
    if (it != keys.end() && *it == brick) {
      const size_t k = size_t(it - keys.begin());
      r.begin = level_.brickBegin[k];
      r.end = level_.brickBegin[k + 1];
    }
    if (count_ == kMaxRuns) count_ = 0;  // never for a brick's window; stays correct anyway
    runs_[count_] = r;
    return runs_[count_++];
  }
  static constexpr int kMaxRuns = 8;
  const Level& level_;
  Run runs_[kMaxRuns];
  int count_ = 0;
};

struct Input {
  const PointSet* cloud;
  uint32_t index;
};

Status Validate(std::span<const PointSet> clouds, uint64_t& total) {
  if (clouds.empty()) return MakeError("brick map: no point clouds given");
  total = 0;
  // What the .bkm format (and so every reader) accepts.
  if (clouds[0].channels.size() > bkm::kMaxChannels || clouds[0].Stride() > int(bkm::kMaxStride))
    return MakeError((clouds[0].name.empty() ? "point cloud" : clouds[0].name) + ": " +
                     std::to_string(clouds[0].channels.size()) + " channels of " + std::to_string(clouds[0].Stride()) +
                     " floats are more than a brick map holds (" + std::to_string(bkm::kMaxChannels) + " channels, " +
                     std::to_string(bkm::kMaxStride) + " floats)");
  for (const PointSet& c : clouds) {
    const std::string name = c.name.empty() ? "point cloud" : c.name;
    if (c.channels != clouds[0].channels)
      return MakeError(name + ": its channels differ from those of " +
                       (clouds[0].name.empty() ? "the first cloud" : clouds[0].name));
    const size_t n = c.positions.size();
    const int stride = c.Stride();
    if (c.normals.size() != n || c.radii.size() != n || c.data.size() != n * size_t(stride))
      return MakeError(name + ": positions, normals, radii and data have inconsistent sizes");
    for (size_t i = 0; i < n; ++i) {
      if (!IsFinite(c.positions[i])) return MakeError(PointWhere(c, i) + ": position is not finite");
      if (!IsFinite(c.normals[i])) return MakeError(PointWhere(c, i) + ": normal is not finite");
      const float r = c.radii[i];
      if (!(r > 0.f) || !std::isfinite(r))
        return MakeError(PointWhere(c, i) + ": radius " + Number(r) + " is not positive and finite");
      for (int j = 0; j < stride; ++j)
        if (!std::isfinite(c.data[i * stride + j]))
          return MakeError(PointWhere(c, i) + ": " + ComponentName(c.channels, j) + " is " +
                           Number(c.data[i * stride + j]));
    }
    total += n;
  }
  if (total == 0) return MakeError((clouds[0].name.empty() ? "point cloud" : clouds[0].name) + ": no points");
  // Points are counted and indexed with int below.
  if (total > uint64_t(std::numeric_limits<int32_t>::max()))
    return MakeError("brick map: " + std::to_string(total) + " points, more than one build takes (2^31 - 1)");
  return {};
}

void Progress(const BuildOptions& o, const char* stage, double f) {
  if (o.progress) o.progress(stage, f);
}

}  // namespace

Expected<BrickMapData> BuildBrickMap(std::span<const PointSet> clouds, const BuildOptions& options) {
  uint64_t total = 0;
  if (Status s = Validate(clouds, total); !s) return Error{s.message()};
  if (options.maxDepth < 0 || options.maxDepth > kMaxDepth)
    return MakeError("brick map: maxdepth " + std::to_string(options.maxDepth) + " is outside [0, " +
                     std::to_string(kMaxDepth) + "]");
  if (!(options.maxError >= 0.f) || !std::isfinite(options.maxError))
    return MakeError("brick map: maxerror must be a finite number >= 0");
  if (!(options.radiusScale > 0.f) || !std::isfinite(options.radiusScale))
    return MakeError("brick map: radiusscale must be a finite number > 0");

  const std::vector<Channel>& channels = clouds[0].channels;
  const int stride = clouds[0].Stride();
  std::vector<Input> inputs;
  inputs.reserve(total);
  for (const PointSet& c : clouds)
    for (size_t i = 0; i < c.Size(); ++i) inputs.push_back({&c, uint32_t(i)});

  // The root cube: the bounding box of the positions, made cubic and padded a
  // little so no point sits on the far faces.
  DVec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  float maxRadius = 0.f;
  for (const Input& in : inputs) {
    lo = glm::min(lo, DVec3(in.cloud->positions[in.index]));
    hi = glm::max(hi, DVec3(in.cloud->positions[in.index]));
    maxRadius = std::max(maxRadius, in.cloud->radii[in.index]);
  }
  double size;
  DVec3 origin;
  if (options.bounds) {
    const auto& [bmin, bmax] = *options.bounds;
    size = std::max({bmax.x - bmin.x, bmax.y - bmin.y, bmax.z - bmin.z});
    if (!IsFinite(bmin) || !IsFinite(bmax) || !(size > 0)) return MakeError("brick map: bad bounds");
    origin = bmin;
    for (const Input& in : inputs) {
      const DVec3 p(in.cloud->positions[in.index]);
      if (glm::any(glm::lessThan(p, origin)) || glm::any(glm::greaterThan(p, origin + size)))
        return MakeError(PointWhere(*in.cloud, in.index) + ": position lies outside the given bounds");
    }
  } else {
    // Points on the far faces land in the last voxel (coordinates are clamped).
    size = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    if (size <= 0) size = 2.0 * maxRadius * options.radiusScale;
    origin = 0.5 * (lo + hi) - DVec3(0.5 * size);
  }

  // Level and finest-level voxel code of every point.
  const double voxel0 = size / kBrickRes;
  const int n = int(inputs.size());
  std::vector<uint8_t> pointLevel(n);
  std::vector<uint64_t> pointKey(n);
  ParallelFor(0, n, 4096, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      const Input& in = inputs[i];
      const double diameter = 2.0 * double(in.cloud->radii[in.index]) * options.radiusScale;
      int d = int(std::ceil(std::log2(voxel0 / diameter) - 1e-9));
      d = std::clamp(d, 0, options.maxDepth);
      const double res = double(kBrickRes) * double(uint64_t(1) << d);
      const DVec3 u = (DVec3(in.cloud->positions[in.index]) - origin) / size * res;
      uint32_t c[3];
      for (int a = 0; a < 3; ++a) c[a] = uint32_t(std::clamp(std::floor(u[a]), 0.0, res - 1));
      pointLevel[i] = uint8_t(d);
      pointKey[i] = morton::Encode(c[0], c[1], c[2]);
    }
  });
  Progress(options, "splat", 0.1);

  // Points of each level, sorted by voxel.
  int deepest = 0;
  for (uint8_t d : pointLevel) deepest = std::max(deepest, int(d));
  std::vector<std::vector<std::pair<uint64_t, uint32_t>>> byLevel(deepest + 1);
  {
    std::vector<size_t> counts(deepest + 1, 0);
    for (uint8_t d : pointLevel) ++counts[d];
    for (int d = 0; d <= deepest; ++d) byLevel[d].reserve(counts[d]);
    for (int i = 0; i < n; ++i) byLevel[pointLevel[i]].push_back({pointKey[i], uint32_t(i)});
    std::vector<uint8_t>().swap(pointLevel);
    std::vector<uint64_t>().swap(pointKey);
    for (auto& v : byLevel) tbb::parallel_sort(v.begin(), v.end());
  }

  // Channel scales for the relative error: the largest magnitude of each
  // channel over all points (one scale for all components of a channel).
  std::vector<double> scale(stride, 0.0);
  {
    int off = 0;
    for (const Channel& ch : channels) {
      const int k = ChannelTypeSize(ch.type);
      double m = 0;
      for (const Input& in : inputs)
        for (int j = 0; j < k; ++j)
          m = std::max(m, double(std::abs(in.cloud->data[size_t(in.index) * stride + off + j])));
      for (int j = 0; j < k; ++j) scale[off + j] = m > 0 ? m : 1.0;
      off += k;
    }
  }

  // Levels bottom-up.
  std::vector<Level> levels(deepest + 1);
  std::vector<double> s(stride), nn(3);
  for (int d = deepest; d >= 0; --d) {
    Level& L = levels[d];
    const Level* below = d < deepest ? &levels[d + 1] : nullptr;
    const auto& pts = byLevel[d];
    size_t i = 0, j = 0;
    const size_t nb = below ? below->keys.size() : 0;
    L.keys.reserve(pts.size() + nb / 2);
    while (i < pts.size() || j < nb) {
      const uint64_t kp = i < pts.size() ? pts[i].first : ~uint64_t(0);
      const uint64_t kb = j < nb ? below->keys[j] >> 3 : ~uint64_t(0);
      if (kp <= kb) {
        const Input& in = inputs[pts[i].second];
        const double r = in.cloud->radii[in.index];
        const double w = r * r;
        const float* v = &in.cloud->data[size_t(in.index) * stride];
        for (int c = 0; c < stride; ++c) s[c] = w * v[c];
        const Vec3 nv = in.cloud->normals[in.index];
        const double len = glm::length(DVec3(nv));
        for (int c = 0; c < 3; ++c) nn[c] = len > 0 ? w * nv[c] / len : 0.0;
        L.Append(kp, w, s.data(), nn.data(), stride);
        ++i;
      } else {
        L.Append(kb, below->weight[j], &below->sums[j * stride], &below->nsum[j * 3], stride);
        ++j;
      }
    }
    L.FindBricks();
    std::vector<std::pair<uint64_t, uint32_t>>().swap(byLevel[d]);
  }
  Progress(options, "splat", 1.0);

  // Prune bottom-up and turn the kept bricks into Brick objects.
  const bool normals = !options.omitGeometry;
  std::vector<std::vector<std::pair<uint64_t, std::shared_ptr<const Brick>>>> kept(deepest + 1);
  std::vector<uint8_t> hasKeptChild, nextHasKeptChild;
  std::vector<float> acc, nextAcc;  // error already carried by each brick
  for (int d = deepest; d >= 0; --d) {
    Level& L = levels[d];
    const size_t nbricks = L.brickKeys.size();
    if (hasKeptChild.size() != nbricks) hasKeptChild.assign(nbricks, 0);
    if (acc.size() != nbricks) acc.assign(nbricks, 0.f);
    std::vector<float> err(nbricks, 0.f);
    std::vector<uint8_t> keep(nbricks, 1);
    if (d > 0) {
      const Level& P = levels[d - 1];
      const int64_t parentRes = int64_t(kBrickRes) << (d - 1);
      ParallelFor(0, int64_t(nbricks), 16, [&](int64_t b0, int64_t b1) {
        std::vector<int64_t> window(216);
        for (int64_t b = b0; b < b1; ++b) {
          if (hasKeptChild[b]) continue;
          uint32_t bx, by, bz;
          morton::Decode(L.brickKeys[b], bx, by, bz);
          // Parent voxels [4*brick - 1, 4*brick + 4] per axis cover every
          // trilinear footprint of this brick's voxel centres. That window
          // spans at most 2 parent bricks per axis: their voxel runs are
          // found once, and a window voxel is searched, when a corner first
          // needs it, within its brick's run (at most 512 keys). Surface
          // bricks fill few voxels, so most of the 216 are never searched.
          const int64_t ox = int64_t(bx) * 4 - 1, oy = int64_t(by) * 4 - 1, oz = int64_t(bz) * 4 - 1;
          ParentRuns runs(P);
          std::fill(window.begin(), window.end(), kNotSearched);
          auto parentVoxel = [&](int x, int y, int z) {
            int64_t& idx = window[(z * 6 + y) * 6 + x];
            if (idx == kNotSearched) {
              const int64_t px = ox + x, py = oy + y, pz = oz + z;
              idx = px >= 0 && py >= 0 && pz >= 0 && px < parentRes && py < parentRes && pz < parentRes
                        ? runs.Find(uint32_t(px), uint32_t(py), uint32_t(pz))
                        : -1;
            }
            return idx;
          };
          float worst = 0.f;
          for (uint32_t v = L.brickBegin[b]; v < L.brickBegin[b + 1]; ++v) {
            uint32_t cx, cy, cz;
            morton::Decode(L.keys[v] & 511, cx, cy, cz);
            // Child voxel c (even/odd) sits at parent coordinate c/2 - 1/4.
            const int base[3] = {int(cx + 1) / 2 - 1, int(cy + 1) / 2 - 1, int(cz + 1) / 2 - 1};
            const double f[3] = {cx & 1 ? 0.25 : 0.75, cy & 1 ? 0.25 : 0.75, cz & 1 ? 0.25 : 0.75};
            double wsum = 0;
            double recon[64];
            double* rec = stride <= 64 ? recon : nullptr;
            std::vector<double> big;
            if (!rec) {
              big.assign(stride, 0.0);
              rec = big.data();
            } else {
              std::fill(rec, rec + stride, 0.0);
            }
            for (int corner = 0; corner < 8; ++corner) {
              const int dx = corner & 1, dy = (corner >> 1) & 1, dz = corner >> 2;
              const int64_t idx = parentVoxel(base[0] + dx + 1, base[1] + dy + 1, base[2] + dz + 1);
              if (idx < 0) continue;
              const double w = (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]);
              const double inv = w / P.weight[idx];
              for (int c = 0; c < stride; ++c) rec[c] += inv * P.sums[idx * stride + c];
              wsum += w;
            }
            if (wsum <= 0) {  // cannot happen: the parent voxel holds this one
              worst = std::numeric_limits<float>::infinity();
              break;
            }
            const double invW = 1.0 / L.weight[v];
            for (int c = 0; c < stride; ++c) {
              const double e = std::abs(rec[c] / wsum - L.sums[size_t(v) * stride + c] * invW) / scale[c];
              worst = std::max(worst, float(e));
            }
          }
          err[b] = worst;
        }
      });
    }
    // Decisions, and what the level above inherits.
    const size_t nparents = d > 0 ? levels[d - 1].brickKeys.size() : 0;
    nextHasKeptChild.assign(nparents, 0);
    nextAcc.assign(nparents, 0.f);
    for (size_t b = 0; b < nbricks; ++b) {
      if (d > 0 && !hasKeptChild[b] && err[b] + acc[b] <= options.maxError) keep[b] = 0;
      if (d == 0) continue;
      const auto& pk = levels[d - 1].brickKeys;
      const size_t parent = std::lower_bound(pk.begin(), pk.end(), L.brickKeys[b] >> 3) - pk.begin();
      if (keep[b])
        nextHasKeptChild[parent] = 1;
      else
        nextAcc[parent] = std::max(nextAcc[parent], err[b] + acc[b]);
    }
    // Kept bricks of this level.
    for (size_t b = 0; b < nbricks; ++b) {
      if (!keep[b]) continue;
      auto brick = std::make_shared<Brick>();
      const uint32_t v0 = L.brickBegin[b], v1 = L.brickBegin[b + 1];
      brick->record = uint32_t(stride + (normals ? 1 : 0));
      brick->records.assign(size_t(v1 - v0) * brick->record, 0.f);
      for (uint32_t v = v0; v < v1; ++v) {
        const int local = int(L.keys[v] & 511);
        brick->mask[local >> 6] |= uint64_t(1) << (local & 63);
        const double inv = 1.0 / L.weight[v];
        float* values = brick->Values(int(v - v0));
        for (int c = 0; c < stride; ++c) values[c] = float(L.sums[size_t(v) * stride + c] * inv);
        if (normals) {
          // The mean normal (shorter than 1 where normals disagree), snorm8.
          std::array<int8_t, 4> n{0, 0, 0, 0};
          for (int c = 0; c < 3; ++c)
            n[c] = int8_t(std::lround(std::clamp(L.nsum[size_t(v) * 3 + c] * inv, -1.0, 1.0) * 127.0));
          brick->SetNormal(int(v - v0), n);
        }
      }
      brick->FinishMask();
      kept[d].push_back({L.brickKeys[b], std::move(brick)});
    }
    if (d < deepest) levels[d + 1].Free();
    hasKeptChild.swap(nextHasKeptChild);
    acc.swap(nextAcc);
    Progress(options, "prune", double(deepest - d + 1) / (deepest + 1));
  }

  // Nodes in breadth-first order (level, then Morton code).
  BrickMapData out;
  BrickMapInfo& info = out.info;
  info.channels = channels;
  info.stride = stride;
  info.hasNormals = normals;
  info.origin = origin;
  info.size = size;
  info.maxError = options.maxError;
  info.radiusScale = options.radiusScale;
  int levelsUsed = 0;
  for (int d = 0; d <= deepest; ++d)
    if (!kept[d].empty()) levelsUsed = d + 1;
  info.levels = levelsUsed;
  size_t nodeCount = 0;
  std::vector<size_t> levelStart(levelsUsed + 1);
  for (int d = 0; d < levelsUsed; ++d) {
    levelStart[d] = nodeCount;
    nodeCount += kept[d].size();
    info.bricksPerLevel.push_back(kept[d].size());
    uint64_t voxels = 0;
    for (auto& kb : kept[d]) voxels += kb.second->count;
    info.voxelsPerLevel.push_back(voxels);
  }
  levelStart[levelsUsed] = nodeCount;
  out.nodes.resize(nodeCount);
  out.bricks.reserve(nodeCount);
  for (int d = 0; d < levelsUsed; ++d) {
    size_t c = 0;  // sweep over the next level's bricks, which are sorted too
    const auto* next = d + 1 < levelsUsed ? &kept[d + 1] : nullptr;
    for (size_t b = 0; b < kept[d].size(); ++b) {
      Node& node = out.nodes[levelStart[d] + b];
      node.level = uint8_t(d);
      if (next) {
        const uint64_t key = kept[d][b].first;
        node.firstChild = uint32_t(levelStart[d + 1] + c);
        while (c < next->size() && ((*next)[c].first >> 3) == key) {
          node.childMask |= uint8_t(1u << ((*next)[c].first & 7));
          ++c;
        }
        if (!node.childMask) node.firstChild = 0;
      }
      out.bricks.push_back(std::move(kept[d][b].second));
    }
  }
  return out;
}

}  // namespace shl
