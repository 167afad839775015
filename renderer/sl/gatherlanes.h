// The per-lane loops of a gather body run with samples as lanes
// (gatherwide.h, Exec::GatherWide in vm.cpp): each touches every (sample,
// point) lane of a chunk, 6,400 lanes per grid in shBake.sl's pass, and
// runs branch-free in SIMD (gatherlanes.cpp is built with -O3). Lanes are
// sample-major: lane k * n + i is sample k of point i.
#pragma once

#include <cstddef>
#include <cstdint>

namespace shl::sl {

// lanes[j] = 1 where hit[j] is set, else 0, for j < count.
void HitLanes(const uint8_t* hit, size_t count, float* lanes);

// A carried float sum r[i] += y over the K samples of each of n points, in
// sample order, only where mask (a byte per lane) is set: the same float
// additions, in the same order, as the one-sample loop makes (a masked lane
// leaves r as it is rather than adding 0, which would turn -0 into +0).
// y is a lane per sample when yVarying, else the one value y[0].
void AddCarried(float* r, const float* y, bool yVarying, const uint8_t* mask, size_t n, size_t K);

// An accumulating shadeop's terms added into each of n points' `per`
// floats (d: point-major), the K samples of a point in order, where mask
// is set: the same additions, in the same order, as one call a sample.
void AddTerms(float* d, const float* terms, const uint8_t* mask, size_t n, size_t K, size_t per);

// normalize() of n varying triples (x, out: three floats a point, apart)
// where mask is set (null: every point): v / length(v), 0 where the
// length is not > 0, the float operations of builtins.cpp's Normalize in
// its order. A gather body normalises every sample's direction.
void NormalizeLanes(const float* x, float* out, const uint8_t* mask, size_t n);

}  // namespace shl::sl
