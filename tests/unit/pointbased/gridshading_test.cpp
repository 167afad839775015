// Point-based lookups over a grid (pointbased/gridshading.h): against
// looking every point up, on a floor beside a wall (smooth: most points
// interpolated) and under the edge of an overhead sheet (a sharp shadow
// edge: the points beside it looked up), with masks and with
// interpolation off.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "pointbased/gridshading.h"

namespace shl::pointbased {
namespace {

// Square disks of side h over [x0, x1] x [y0, y1] at height z facing up or down.
void AddSheet(std::vector<Surfel>& s, float x0, float x1, float y0, float y1, float z, float nz, float h,
              const Vec3& radiosity) {
  for (float y = y0 + h / 2; y < y1; y += h)
    for (float x = x0 + h / 2; x < x1; x += h) s.push_back({Vec3(x, y, z), Vec3(0, 0, nz), h * h, radiosity});
}

struct Floor {
  int nu, nv;
  std::vector<Vec3> P, N;
};

// An nu x nv grid of floor points facing up, spacing `step` from (x0, y0).
Floor FloorGrid(int nu, int nv, float x0, float y0, float step) {
  Floor g{nu, nv, {}, {}};
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) g.P.push_back(Vec3(x0 + step * float(i), y0 + step * float(j), 0)), g.N.push_back(Vec3(0, 0, 1));
  return g;
}

struct Difference {
  double mean = 0, worst = 0;
};

Difference Compare(const std::vector<PointBasedResult>& a, const std::vector<PointBasedResult>& b) {
  Difference d;
  for (size_t k = 0; k < a.size(); ++k) {
    double e = std::abs(a[k].occlusion - b[k].occlusion);
    for (int c = 0; c < 3; ++c) e = std::max(e, double(std::abs(a[k].indirect[c] - b[k].indirect[c])));
    d.mean += e / double(a.size()), d.worst = std::max(d.worst, e);
  }
  return d;
}

std::vector<PointBasedResult> LookEveryPointUp(const SurfelTree& tree, const Floor& g) {
  PointBasedShader shader({});
  std::vector<PointBasedResult> out(g.P.size());
  shader.ShadeMany(tree, g.P.data(), g.N.data(), g.P.size(), out.data());
  return out;
}

// ShadeGrid at maxVariation 0.02 into out, against looking every point up
// (d); returns the number of points looked up.
size_t InterpolateAndCompare(const SurfelTree& tree, const Floor& g, const char* label,
                             std::vector<PointBasedResult>& out, Difference& d) {
  const std::vector<PointBasedResult> exact = LookEveryPointUp(tree, g);
  PointBasedShader shader({});
  out.assign(g.P.size(), {});
  const size_t looked = ShadeGrid(shader, tree, g.P.data(), g.N.data(), nullptr, g.nu, g.nv, 0.02f, out.data());
  d = Compare(out, exact);
  std::printf("%s: %zu of %zu points looked up; mean difference %.5f, max %.5f\n", label, looked, g.P.size(), d.mean,
              d.worst);
  return looked;
}

TEST(PointBasedGrid, ASmoothFieldIsMostlyInterpolatedAndAgreesWithLookingEveryPointUp) {
  // A grey floor with a red wall beside it and a green one further off:
  // occlusion and colour bleeding fall off smoothly across the grid.
  std::vector<Surfel> s;
  AddSheet(s, -3, 3, -3, 3, 0, 1, 0.02f, Vec3(0.5f));
  for (float z = 0.01f; z < 1; z += 0.02f)
    for (float y = -2; y < 2; y += 0.02f) {
      s.push_back({Vec3(0.6f, y, z), Vec3(-1, 0, 0), 0.0004f, Vec3(1, 0, 0)});
      s.push_back({Vec3(-2.5f, y, z), Vec3(1, 0, 0), 0.0004f, Vec3(0, 1, 0)});
    }
  const SurfelTree tree = SurfelTree::Build(std::move(s));
  const Floor g = FloorGrid(17, 13, 0.1f, -0.1f, 0.01f);
  std::vector<PointBasedResult> out;
  Difference d;
  const size_t looked = InterpolateAndCompare(tree, g, "smooth field", out, d);
  // The lattice: 9 x 7 of 17 x 13 vertices; every other point between.
  EXPECT_GE(looked, size_t(9 * 7));
  EXPECT_LT(looked, g.P.size() / 2);
  EXPECT_LT(d.mean, 0.002);
  EXPECT_LT(d.worst, 0.01);
  for (const PointBasedResult& r : out) EXPECT_GT(r.indirect.x, r.indirect.y);  // the near wall is red
}

TEST(PointBasedGrid, PointsBesideASharpShadowEdgeAreLookedUp) {
  // A black sheet low over the floor, its edge at x = 0 across the grid:
  // occlusion jumps from about 0.9 to 0.1 within a couple of points.
  std::vector<Surfel> s;
  AddSheet(s, -0.3f, 0, -0.3f, 0.3f, 0.01f, -1, 0.004f, Vec3(0));
  const SurfelTree tree = SurfelTree::Build(std::move(s));
  const Floor g = FloorGrid(21, 5, -0.0405f, 0, 0.004f);
  const std::vector<PointBasedResult> exact = LookEveryPointUp(tree, g);
  EXPECT_GT(exact.front().occlusion, 0.8f);
  EXPECT_LT(exact[size_t(g.nu - 1)].occlusion, 0.2f);
  std::vector<PointBasedResult> out;
  Difference d;
  const size_t looked = InterpolateAndCompare(tree, g, "shadow edge", out, d);
  EXPECT_GT(looked, size_t(11 * 3));  // more than the lattice
  EXPECT_LT(looked, g.P.size());      // the flat parts interpolated
  // Wherever a point was interpolated its neighbours agreed within 0.02,
  // and it lies between them.
  EXPECT_LT(d.worst, 0.02);
}

TEST(PointBasedGrid, MasksAndNoInterpolation) {
  std::vector<Surfel> s;
  AddSheet(s, -1, 1, -1, 1, 0.3f, -1, 0.05f, Vec3(0.5f, 0.2f, 0.1f));
  const SurfelTree tree = SurfelTree::Build(std::move(s));
  const Floor g = FloorGrid(7, 5, -0.03f, -0.02f, 0.01f);
  const size_t n = g.P.size();
  std::vector<uint8_t> active(n, 1);
  active[size_t(2 * g.nu + 2)] = 0;  // a lattice vertex off: the points around it are looked up
  active[size_t(3)] = 0;             // an in-between point off: left alone
  PointBasedResult sentinel;
  sentinel.occlusion = -7;
  {
    PointBasedShader shader({});
    std::vector<PointBasedResult> out(n, sentinel);
    const size_t looked = ShadeGrid(shader, tree, g.P.data(), g.N.data(), active.data(), g.nu, g.nv, 0.5f, out.data());
    EXPECT_EQ(out[3].occlusion, -7.0f);
    EXPECT_EQ(out[size_t(2 * g.nu + 2)].occlusion, -7.0f);
    // The lattice's 4 x 3 less the one off, and the 8 points around it.
    EXPECT_EQ(looked, size_t(4 * 3 - 1 + 8));
    for (size_t k = 0; k < n; ++k)
      if (active[k]) {
        EXPECT_GT(out[k].occlusion, 0.3f) << k;
      }
  }
  {
    // maxVariation 0: every active point looked up, as ShadeMany of them in order.
    std::vector<Vec3> P, N;
    for (size_t k = 0; k < n; ++k)
      if (active[k]) P.push_back(g.P[k]), N.push_back(g.N[k]);
    PointBasedShader alone({}), grid({});
    std::vector<PointBasedResult> many(P.size()), out(n, sentinel);
    alone.ShadeMany(tree, P.data(), N.data(), P.size(), many.data());
    EXPECT_EQ(ShadeGrid(grid, tree, g.P.data(), g.N.data(), active.data(), g.nu, g.nv, 0, out.data()), P.size());
    size_t m = 0;
    for (size_t k = 0; k < n; ++k) {
      if (!active[k]) {
        EXPECT_EQ(out[k].occlusion, -7.0f);
        continue;
      }
      EXPECT_EQ(out[k].occlusion, many[m].occlusion) << k;
      EXPECT_EQ(out[k].indirect, many[m].indirect) << k;
      ++m;
    }
    EXPECT_EQ(ShadeGrid(grid, tree, g.P.data(), g.N.data(), nullptr, g.nu, g.nv, NAN, out.data()), n);
  }
}

}  // namespace
}  // namespace shl::pointbased
