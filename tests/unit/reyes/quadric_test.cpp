// Speed work on thesis listing 2.1 that must not change what is rendered:
// the quadrics' separable lattices and exact derivatives against Eval and
// brute-force central differences, and the pixel filters' weight tables
// against the filter functions.
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/reyes/filtertable.h"
#include "renderer/reyes/quadric.h"

namespace shl::reyes {
namespace {

// Every quadric kind with a partial sweep and a partial profile.
std::vector<Quadric> AllQuadrics() {
  std::vector<Quadric> out;
  auto add = [&](QuadricKind kind, std::vector<double> args, double thetaDegrees) {
    Quadric q;
    q.kind = kind;
    if (kind == QuadricKind::Hyperboloid) {
      q.p1 = DVec3(args[0], args[1], args[2]), q.p2 = DVec3(args[3], args[4], args[5]);
    } else {
      q.a = args[0], q.b = args[1], q.c = args.size() > 2 ? args[2] : 0, q.d = args.size() > 3 ? args[3] : 0;
    }
    q.thetaMax = thetaDegrees * kPi / 180;
    out.push_back(q);
  };
  add(QuadricKind::Sphere, {1.5, -0.7, 1.2}, 300);
  add(QuadricKind::Sphere, {-1, -1, 1}, 360);  // a negative radius, poles included
  add(QuadricKind::Cylinder, {0.5, -1, 2}, 270);
  add(QuadricKind::Cone, {2, 0.75}, 200);
  add(QuadricKind::Disk, {0.3, 1.25}, 120);
  add(QuadricKind::Paraboloid, {1, 0.2, 1.5}, 330);
  add(QuadricKind::Hyperboloid, {1, -0.5, -1, 0.25, 1, 1}, 250);
  add(QuadricKind::Torus, {1, 0.25, -0.5, 4}, 310);
  return out;
}

TEST(QuadricDicing, LatticesAreEvalsPointsToTheLastBit) {
  // Neighbouring pieces meet on shared edge polylines only if a point is
  // the same bits whether a lattice, a grid or Eval computes it.
  for (const Quadric& q : AllQuadrics()) {
    const int nu = 7, nv = 5;
    const double ua = 0.125, ub = 0.625, va = 0.25, vb = 1;
    std::vector<DVec3> P(nu * nv), du(nu * nv), dv(nu * nv);
    q.EvalLattice(ua, ub, nu, va, vb, nv, P.data(), du.data(), dv.data());
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const double u = ua + (ub - ua) * i / (nu - 1), v = va + (vb - va) * j / (nv - 1);
        const DVec3 e = q.Eval(u, v);
        DVec3 eu, ev;
        q.Derivatives(u, v, eu, ev);
        for (int k = 0; k < 3; ++k) {
          EXPECT_EQ(P[size_t(j * nu + i)][k], e[k]) << int(q.kind) << " " << i << " " << j;
          EXPECT_EQ(du[size_t(j * nu + i)][k], eu[k]);
          EXPECT_EQ(dv[size_t(j * nu + i)][k], ev[k]);
        }
      }
  }
}

TEST(QuadricDicing, DerivativesAreThoseOfCentralDifferences) {
  for (const Quadric& q : AllQuadrics())
    for (double u : {0.0, 0.1, 0.5, 0.93, 1.0})
      for (double v : {0.05, 0.3, 0.5, 0.77, 0.95}) {
        DVec3 du, dv;
        q.Derivatives(u, v, du, dv);
        // Brute force: central differences of the points, step 1e-6.
        const double h = 1e-6;
        const DVec3 fu = (q.Eval(u + h, v) - q.Eval(u - h, v)) / (2 * h);
        const DVec3 fv = (q.Eval(u, v + h) - q.Eval(u, v - h)) / (2 * h);
        const double scale = 1 + glm::length(fu) + glm::length(fv);
        for (int k = 0; k < 3; ++k) {
          EXPECT_NEAR(du[k], fu[k], 1e-6 * scale) << int(q.kind) << " u " << u << " v " << v;
          EXPECT_NEAR(dv[k], fv[k], 1e-6 * scale) << int(q.kind) << " u " << u << " v " << v;
        }
      }
}

TEST(QuadricDicing, ASpheresLatticePointsLieOnItAtTheirLatitudes) {
  Quadric q;  // RISpec: Sphere 2 -1 1.5 180
  q.a = 2, q.b = -1, q.c = 1.5, q.thetaMax = kPi;
  std::vector<DVec3> P(9 * 9);
  q.EvalLattice(0, 1, 9, 0, 1, 9, P.data(), nullptr, nullptr);
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 9; ++i) {
      const DVec3& p = P[size_t(j * 9 + i)];
      EXPECT_NEAR(glm::length(p), 2, 1e-12);
      EXPECT_NEAR(std::atan2(p.y, p.x), kPi * i / 8, 1e-12);
      const double phiMin = std::asin(-0.5), phiMax = std::asin(0.75);
      EXPECT_NEAR(std::asin(p.z / 2), phiMin + (phiMax - phiMin) * j / 8, 1e-9);
    }
}

TEST(FilterTables, WeightsAreTheFiltersWithin1e5OfThePeak) {
  const char* names[] = {"box",  "triangle", "gaussian", "separable-catmull-rom", "sinc",
                         "mitchell", "blackman-harris", "catmull-rom", "disk", "RiGaussianFilter"};
  const float widths[][2] = {{1, 1}, {2, 2}, {3, 1.5f}, {4, 4}, {6, 5}};
  for (const char* name : names)
    for (const auto& w : widths) {
      PixelFilter f;
      f.name = name, f.func = FindFilter(name), f.xWidth = w[0], f.yWidth = w[1];
      ASSERT_NE(f.func, nullptr) << name;
      const FilterTable table(f);
      const float peak = std::abs(f(0, 0));
      int inside = 0;
      // A lattice of offsets over twice the support, off the lattice of the table.
      for (int iy = -60; iy <= 60; ++iy)
        for (int ix = -60; ix <= 60; ++ix) {
          const float x = ix * w[0] / 60.f + 0.0013f, y = iy * w[1] / 60.f - 0.0029f;
          const float expect = f(x, y), got = table(x, y);
          EXPECT_NEAR(got, expect, 1e-5f * peak) << name << " " << w[0] << "x" << w[1] << " at " << x << ", "
                                                         << y;
          if (expect == 0) EXPECT_EQ(got, 0.f) << name << " at " << x << ", " << y;
          inside += expect != 0;
          // --- perf21: the hider's per-axis factors combine to the table's
          // weight to the bit (a zero's sign aside), on the lattice and on
          // the widths' edges.
          if (table.Separable())
            for (const float ex : {x, ix * w[0] / 60.f})
              for (const float ey : {y, iy * w[1] / 60.f}) {
                const float weight = table(ex, ey), combined = table.Combine(table.FactorX(ex), table.FactorY(ey));
                if (weight == 0) {
                  EXPECT_EQ(combined, 0.f) << name << " at " << ex << ", " << ey;
                } else {
                  EXPECT_EQ(std::memcmp(&weight, &combined, sizeof weight), 0) << name << " at " << ex << ", " << ey;
                }
                if (table.NonNegative()) {
                  EXPECT_GE(weight, 0.f) << name;
                }
              }
        }
      EXPECT_GT(inside, 100) << name;
    }
}

TEST(FilterTables, TheFiltersWithoutNegativeLobesAreNonNegative) {  // --- perf21: blank buckets
  for (const char* name : {"box", "triangle", "gaussian", "sinc", "mitchell", "separable-catmull-rom", "catmull-rom"}) {
    PixelFilter f;
    f.name = name, f.func = FindFilter(name), f.xWidth = f.yWidth = 4;
    const bool expect = std::string(name) == "box" || std::string(name) == "triangle" || std::string(name) == "gaussian";
    EXPECT_EQ(FilterTable(f).NonNegative(), expect) << name;
  }
}

}  // namespace
}  // namespace shl::reyes
