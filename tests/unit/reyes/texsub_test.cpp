// texsub: the speed work on the bench scenes keeps what the renderer
// computes. SubdivFace's derivatives come from OpenSubdiv's evaluation of
// the limit surface (with the point) instead of central differences of
// Eval wherever OpenSubdiv's are exact: either way they must agree with
// those differences, taken here independently, on regular faces, on
// creased ones, around extraordinary vertices, on the quadrilateral
// sub-faces of an n-sided face and on Loop triangles' sub-faces; and the
// lattice's points must be Eval's to the bit.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/reyes/subdiv.h"
#include "renderer/ri/params.h"

namespace shl::reyes {
namespace {

std::vector<std::unique_ptr<ParametricSurface>> Faces(const char* scheme, std::vector<int> counts,
                                                      std::vector<int> indices, std::vector<float> points,
                                                      std::vector<std::string> tags = {}, std::vector<int> nArgs = {},
                                                      std::vector<int> ints = {}, std::vector<float> floats = {}) {
  ri::ParamList params;
  params.Add("P", ri::Declaration{ri::StorageClass::Vertex, ri::ParamType::Point}).floats = std::move(points);
  std::vector<std::unique_ptr<ParametricSurface>> faces;
  std::vector<std::string> warnings;
  SubdivisionFaces(scheme, counts, indices, tags, nArgs, ints, floats, params, faces, warnings);
  EXPECT_TRUE(warnings.empty()) << warnings[0];
  return faces;
}

// Central differences of Eval with a step far above double rounding and
// far below the surface's curvature.
void Differences(const ParametricSurface& f, double u, double v, DVec3& du, DVec3& dv) {
  constexpr double h = 1e-5;
  du = (f.Eval(u + h, v) - f.Eval(u - h, v)) / (2 * h);
  dv = (f.Eval(u, v + h) - f.Eval(u, v - h)) / (2 * h);
}

// Every face's derivatives on a lattice inside (0, 1)^2 against the
// differences, relative to the face's size; the lattice's points against
// Eval, exactly.
void ExpectExactDerivatives(const std::vector<std::unique_ptr<ParametricSurface>>& faces) {
  ASSERT_FALSE(faces.empty());
  constexpr int n = 6;
  for (size_t k = 0; k < faces.size(); ++k) {
    const ParametricSurface& f = *faces[k];
    const double lo = 0.02, hi = 0.98;
    std::vector<DVec3> P(n * n), dPdu(n * n), dPdv(n * n);
    f.EvalLattice(lo, hi, n, lo, hi, n, P.data(), dPdu.data(), dPdv.data());
    const double size = glm::length(f.Eval(1, 1) - f.Eval(0, 0)) + glm::length(f.Eval(1, 0) - f.Eval(0, 1));
    ASSERT_GT(size, 0);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double u = lo + (hi - lo) * i / (n - 1), v = lo + (hi - lo) * j / (n - 1);
        const size_t at = size_t(j) * n + size_t(i);
        const DVec3 p = f.Eval(u, v);
        ASSERT_EQ(P[at].x, p.x) << "face " << k;
        ASSERT_EQ(P[at].y, p.y) << "face " << k;
        ASSERT_EQ(P[at].z, p.z) << "face " << k;
        DVec3 du, dv, eu, ev;
        Differences(f, u, v, du, dv);
        f.Derivatives(u, v, eu, ev);
        EXPECT_LT(glm::length(eu - du), 1e-6 * size) << "face " << k << " at " << u << " " << v;
        EXPECT_LT(glm::length(ev - dv), 1e-6 * size) << "face " << k << " at " << u << " " << v;
        EXPECT_EQ(glm::length(dPdu[at] - eu), 0) << "face " << k;
        EXPECT_EQ(glm::length(dPdv[at] - ev), 0) << "face " << k;
        // Not a degenerate agreement: the surface has a tangent plane here.
        EXPECT_GT(glm::length(glm::cross(eu, ev)), 1e-3 * size * size) << "face " << k;
      }
  }
}

// A torus cage of nu x nv quads (radii 1 and 0.4): every vertex has
// valence 4, every face is a regular patch. triangles: each quad cut along
// the same diagonal, valence 6 everywhere (regular for Loop).
void Torus(int nu, int nv, bool triangles, std::vector<int>& counts, std::vector<int>& indices,
           std::vector<float>& points) {
  auto id = [&](int i, int j) { return (j % nv) * nu + (i % nu); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (triangles) {
        counts.insert(counts.end(), {3, 3});
        indices.insert(indices.end(), {a, b, c, a, c, d});
      } else {
        counts.push_back(4);
        indices.insert(indices.end(), {a, b, c, d});
      }
      const double ta = 2 * 3.14159265358979 * j / nv, tb = 2 * 3.14159265358979 * i / nu;
      const double r = 1 + 0.4 * std::cos(ta);
      points.insert(points.end(), {float(r * std::cos(tb)), float(r * std::sin(tb)), float(0.4 * std::sin(ta))});
    }
}

TEST(TexsubSubdiv, RegularTorusDerivativesAreTheLimitSurfacesOwn) {
  std::vector<int> counts, indices;
  std::vector<float> points;
  Torus(8, 6, false, counts, indices, points);
  const auto faces = Faces("catmull-clark", counts, indices, points);
  EXPECT_EQ(faces.size(), 48u);
  ExpectExactDerivatives(faces);
}

TEST(TexsubSubdiv, RegularLoopTorusSubFacesHaveTheLimitSurfacesDerivatives) {
  // Each triangle's three quadrilateral sub-faces map bilinearly into it.
  std::vector<int> counts, indices;
  std::vector<float> points;
  Torus(8, 6, true, counts, indices, points);
  const auto faces = Faces("loop", counts, indices, points);
  EXPECT_EQ(faces.size(), 3u * 96u);
  ExpectExactDerivatives(faces);
}

// Irregular only by creases (one infinitely sharp ring, one of sharpness
// 2, as in scripts/bench-shrender's subdiv): OpenSubdiv's derivatives are
// still exact, and the faces take them.
TEST(TexsubSubdiv, CreasedTorusDerivativesAreTheLimitSurfacesOwn) {
  std::vector<int> counts, indices;
  std::vector<float> points;
  const int nu = 8, nv = 6;
  Torus(nu, nv, false, counts, indices, points);
  std::vector<int> creases;
  for (int i = 0; i <= nu; ++i) creases.push_back(i % nu);
  for (int i = 0; i <= nu; ++i) creases.push_back((nv / 2) * nu + i % nu);
  for (const std::vector<float>& sharpness : {std::vector<float>{10, 2}, std::vector<float>{1.5f, 0.7f}}) {
    const auto faces = Faces("catmull-clark", counts, indices, points, {"crease", "crease"}, {nu + 1, 1, nu + 1, 1},
                             creases, sharpness);
    EXPECT_EQ(faces.size(), 48u);
    ExpectExactDerivatives(faces);
  }
}

// Irregular faces keep the differences (see subdiv.cpp): still the same.
TEST(TexsubSubdiv, CubeCageDerivativesAreTheLimitSurfacesOwn) {
  // Every corner of the cube is extraordinary (valence 3).
  ExpectExactDerivatives(Faces("catmull-clark", {4, 4, 4, 4, 4, 4},
                               {0, 1, 3, 2, 2, 3, 5, 4, 4, 5, 7, 6, 6, 7, 1, 0, 1, 7, 5, 3, 6, 0, 2, 4},
                               {-1, -1, 1, 1, -1, 1, -1, 1, 1, 1, 1, 1, -1, 1, -1, 1, 1, -1, -1, -1, -1, 1, -1, -1}));
}

TEST(TexsubSubdiv, PentagonalPrismSubFacesHaveTheLimitSurfacesDerivatives) {
  // Two pentagons (five quadrilateral sub-faces each) joined by five quads.
  std::vector<float> pts;
  for (int z = 0; z < 2; ++z)
    for (int k = 0; k < 5; ++k) {
      const double a = 2 * 3.14159265358979 * k / 5;
      pts.insert(pts.end(), {float(std::cos(a)), float(std::sin(a)), float(2 * z - 1)});
    }
  std::vector<int> counts = {5, 5}, indices = {4, 3, 2, 1, 0, 5, 6, 7, 8, 9};
  for (int k = 0; k < 5; ++k) {
    counts.push_back(4);
    indices.insert(indices.end(), {k, (k + 1) % 5, 5 + (k + 1) % 5, 5 + k});
  }
  const auto faces = Faces("catmull-clark", counts, indices, pts);
  EXPECT_EQ(faces.size(), 15u);
  ExpectExactDerivatives(faces);
}

TEST(TexsubSubdiv, LoopTriangleSubFacesHaveTheLimitSurfacesDerivatives) {
  const auto faces = Faces("loop", {3, 3, 3, 3}, {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2},
                           {1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1});
  EXPECT_EQ(faces.size(), 12u);  // three quadrilaterals per triangle
  ExpectExactDerivatives(faces);
}

}  // namespace
}  // namespace shl::reyes
