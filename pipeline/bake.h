// The SH bake of a point cloud (thesis 4.1 test bench and shBake.sl, eq. 2.12
// and 2.13), shared by shbake, its tests and the benchmark.
//
// For each point: N sample directions of the chosen distribution on the full
// sphere (default, the thesis' gather with angle PI) or on the hemisphere the
// normal faces, mapped into a per-point frame whose z axis is the normal and
// which is turned about the normal by a per-point angle drawn from a hash of
// (seed, point index) (so neighbouring points do not share one pattern, and
// a point's result depends only on its index: runs with any thread count or
// shard split are bit-identical). Rays go to Embree in streams of 16 points'
// rays (the fastest path measured on these machines), the points taken along
// a Morton curve of their positions whatever their order in the input
// (results are written back in input order). The visible samples
// are projected with eq. 2.13: c_i = w sum_k f(w_k) Y_i(w_k), w = 4pi/N
// (sphere) or 2pi/N (hemisphere), f = V (visibility transfer) or
// V max(n.w, 0) (shadowed diffuse transfer, eq. 2.12). Directions outside
// the sampled domain count as f = 0.
//
// Frame of the coefficients: by default the cloud's world2eye camera space,
// as in the thesis (shBake.sl samples directions in "current" = camera space
// and shRelight.sl transforms the light by the cloud's world2eye before the
// dot product): Y_i is evaluated at normalize(world2eye3x3 * w_world). With
// an identity world2eye (clouds from meshtoptc without --camera) camera and
// world space coincide. BakeFrame::World evaluates at w_world instead.
// shrelight must be told the same frame (both default to Eye).
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "raytrace/scene.h"
#include "shadeops/sh/sampling.h"
#include "util/error.h"
#include "util/math.h"
#include "util/progress.h"

namespace shl {

enum class Transfer { Visibility, Diffuse };
enum class BakeFrame { Eye, World };

Expected<Transfer> ParseTransfer(const std::string& name);   // visibility | diffuse
Expected<BakeFrame> ParseBakeFrame(const std::string& name); // eye | world

// Channel names coeff_00..coeff_99 hold at most 100 coefficients: 10 bands.
inline constexpr int kBakeMaxBands = 10;
inline constexpr int kBakeMaxSamples = 1 << 20;

struct BakeOptions {
  int bands = 4;
  int samples = 256;   // rays per point
  SampleDistribution distribution = SampleDistribution::Hammersley;
  bool hemisphere = false;
  Transfer transfer = Transfer::Visibility;
  // Ray tnear in world units; a negative value means "the point's own
  // radius" (keeps neighbouring disks on curved surfaces from occluding
  // grazing rays; see raytrace/scene.h for the self-intersection rule).
  float bias = -1;
  float maxDistance = std::numeric_limits<float>::infinity();
  uint64_t seed = 0;
  BakeFrame frame = BakeFrame::Eye;

  Status Validate() const;
  int Coefficients() const { return bands * bands; }
};

// The points to bake and the camera whose space the coefficients are in.
struct BakePoints {
  std::span<const Vec3> positions;
  std::span<const Vec3> normals;  // unit length (checked by CheckBakeNormals)
  std::span<const float> radii;
  Mat4 worldToEye{1.0f};          // column-vector form (see camera.h)
};

// One line naming the first point with a zero or non-finite normal or a
// non-finite position/radius.
Status CheckBakeInput(const BakePoints& points, const std::string& name);

// Points per ray stream; shard boundaries are multiples of it.
inline constexpr size_t kBakeBatch = 16;

// Shard i of n: a contiguous, batch-aligned range of [0, count).
struct PointRange {
  size_t begin = 0, end = 0;
};
Expected<PointRange> ShardRange(size_t count, int shard, int shards);
// "i/N" with 0 <= i < N.
Status ParseShard(const std::string& text, int& shard, int& shards);

// Bakes points [range.begin, range.end): coefficients[(p - begin) * nc + i]
// and occlusion[p - begin] (the fraction of blocked samples; the thesis'
// Ci = 1 - occlusion). progress (may be null) advances by points.
Status Bake(const Scene& scene, const BakePoints& points, PointRange range, const BakeOptions& options,
            std::span<float> coefficients, std::span<float> occlusion, ProgressBar* progress = nullptr);

// The same into strided outputs: point p's coefficients start at
// coefficients + (p - begin) * stride and its occlusion is at
// occlusion[(p - begin) * stride], e.g. both interleaved in the point-major
// record a writer takes (stride = coefficients + 1), with no extra copy.
struct BakeOutput {
  float* coefficients = nullptr;
  float* occlusion = nullptr;
  size_t stride = 0;  // floats from one point's record to the next
};
Status Bake(const Scene& scene, const BakePoints& points, PointRange range, const BakeOptions& options,
            const BakeOutput& output, ProgressBar* progress = nullptr);

// Brute-force reference for one point: `samples` independent uniformly
// random directions (sphere or hemisphere as options say), one rtcOccluded1
// query each, the generic SH recurrence in double precision. Shares nothing
// with Bake but the scene, so tests can compare the two.
Status BakeReference(const Scene& scene, const Vec3& position, const Vec3& normal, float radius,
                     const Mat4& worldToEye, const BakeOptions& options, uint64_t samples,
                     uint64_t rngSeed, std::span<double> coefficients, double& occlusion);

// The ray origins, directions and tnear/tfar one point of Bake uses; for the
// benchmark's raw-Embree baseline over exactly the same rays.
void BakeRays(const BakePoints& points, size_t index, const BakeOptions& options,
              const std::vector<Vec3>& localSamples, Ray* rays);
// The local (z = normal) sample set of the options.
std::vector<Vec3> BakeLocalSamples(const BakeOptions& options);

}  // namespace shl
