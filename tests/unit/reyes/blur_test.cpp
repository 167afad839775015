// Blur speed-ups that must not change the image: the depth floor of a
// micropolygon under depth of field or motion (blurdepth.h) against a
// brute-force evaluation of the hider's float arithmetic at many lens
// points (or times) and samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "renderer/reyes/blurdepth.h"
#include "util/random.h"

namespace shl::reyes {
namespace {

struct Pt {
  float x, y;
};

// The hider's edge function, from the lesser endpoint (x, then y).
float Edge(Pt p, Pt q, float x, float y, bool* flip) {
  *flip = q.x < p.x || (q.x == p.x && q.y < p.y);
  if (*flip) std::swap(p, q);
  return (q.x - p.x) * (y - p.y) - (q.y - p.y) * (x - p.x);
}

// The hider's inside test and float weights of (x, y) in triangle t, and
// the depth it interpolates from z; false outside (or degenerate).
bool Depth(const Pt t[3], const float z[3], float x, float y, float* depth) {
  float l[3];
  for (int k = 0; k < 3; ++k) {
    Pt p = t[(k + 1) % 3], q = t[(k + 2) % 3];
    bool flip;
    const float er = Edge(p, q, t[k].x, t[k].y, &flip);
    if (er == 0) return false;
    if (flip) std::swap(p, q);
    const float dx = q.x - p.x, dy = q.y - p.y;
    const float e = dx * (y - p.y) - dy * (x - p.x);
    const float nx = -dy * (er > 0 ? 1 : -1), ny = dx * (er > 0 ? 1 : -1);
    if (e == 0 ? !(nx > 0 || (nx == 0 && ny > 0)) : (e > 0) != (er > 0)) return false;
    l[k] = e / er;
  }
  *depth = l[0] * z[0] + l[1] * z[1] + l[2] * z[2];
  return true;
}

TEST(DepthFloor, NoSampleOfTheQuadThroughAnyLensPointLiesBeforeIt) {
  SplitMix64 rng{7};
  const auto uniform = [&](double a, double b) { return a + (b - a) * rng.UniformFloat(); };
  int useful = 0, hits = 0, quads = 400;
  for (int q = 0; q < quads; ++q) {
    // Quads a few pixels wide anywhere on a 2K raster, one in four a
    // sliver (a micropolygon seen edge-on), depths varying across them,
    // shifts of a circle of confusion up to 30 pixels differing by corner
    // a little (as depth across a micropolygon makes them) or, one in
    // eight, by 5%.
    const double cx = uniform(0, 2048), cy = uniform(0, 2048), size = uniform(0.2, 4);
    const double thin = q % 4 == 0 ? uniform(1e-5, 1e-2) : 1;
    const double angle = uniform(0, 6.3), ca = std::cos(angle), sa = std::sin(angle);
    const double unit[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    const double coc = uniform(-30, 30), spread = q % 8 == 1 ? 0.05 : 0.002;
    double p[4][2], k[4][2];
    float z[4];
    for (int c = 0; c < 4; ++c) {
      const double u = (unit[c][0] + uniform(-0.2, 0.2)) * size, v = (unit[c][1] + uniform(-0.2, 0.2)) * size * thin;
      p[c][0] = cx + ca * u - sa * v, p[c][1] = cy + sa * u + ca * v;
      k[c][0] = coc * (1 + uniform(-spread, spread)), k[c][1] = -coc * (1 + uniform(-spread, spread));
      z[c] = float(uniform(5, 5.1));
    }
    // One in three bends (a moving corner off its line) by up to a twentieth of a pixel.
    const double bend = q % 3 == 2 ? uniform(0, 0.05) : 0;
    const float floor = QuadDepthFloor(p, k, z, bend);
    const float zMin = std::min(std::min(z[0], z[1]), std::min(z[2], z[3]));
    ASSERT_LE(floor, zMin);
    if (thin == 1 && spread < 0.01 && bend == 0 && size > 1 && floor >= zMin * (1 - 1e-4f)) ++useful;
    for (int lens = 0; lens < 40; ++lens) {
      const double lx = uniform(-1, 1), ly = uniform(-1, 1);
      Pt at[4];
      float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
      for (int c = 0; c < 4; ++c) {
        at[c] = {float(p[c][0] + k[c][0] * lx + uniform(-bend, bend)), float(p[c][1] + k[c][1] * ly + uniform(-bend, bend))};
        x0 = std::min(x0, at[c].x), x1 = std::max(x1, at[c].x), y0 = std::min(y0, at[c].y), y1 = std::max(y1, at[c].y);
      }
      for (int s = 0; s < 40; ++s) {
        const float x = float(uniform(x0, x1)), y = float(uniform(y0, y1));
        const Pt first[3] = {at[0], at[1], at[2]}, second[3] = {at[0], at[2], at[3]};
        const float z1[3] = {z[0], z[1], z[2]}, z2[3] = {z[0], z[2], z[3]};
        float depth;
        if (Depth(first, z1, x, y, &depth) || Depth(second, z2, x, y, &depth)) {
          ++hits;
          ASSERT_GE(depth, floor) << "quad " << q;
        }
      }
    }
  }
  EXPECT_GT(hits, 100000);
  // The floor is useful (within 1e-4 of the nearest corner) for quads a
  // pixel or more wide, not slivers, whose shifts differ little, without
  // bend: about (3/4 - 1/8) * 2/3 * 3/4 of them.
  EXPECT_GE(useful, quads / 4);
}

TEST(DepthFloor, NoneForADegenerateQuadOrOneAtTheEye) {
  const double p[4][2] = {{10, 10}, {11, 10}, {12, 10}, {13, 10}}, k[4][2] = {};
  const float z[4] = {5, 5, 5, 5};
  EXPECT_EQ(QuadDepthFloor(p, k, z), -INFINITY);
  const double square[4][2] = {{10, 10}, {11, 10}, {11, 11}, {10, 11}};
  const float atEye[4] = {0, 5, 5, 5};
  EXPECT_EQ(QuadDepthFloor(square, k, atEye), -INFINITY);
  EXPECT_NEAR(QuadDepthFloor(square, k, z), 5, 5e-5);
}

}  // namespace
}  // namespace shl::reyes
