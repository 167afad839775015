// shfacts: prints spherical-harmonic facts a user can check against the
// literature (thesis listing 4.1 / appendix B, Ramamoorthi eq. 24-31): the
// basis functions of bands 0..3 in closed form with their values at a fixed
// direction from both evaluators, the clamped-cosine constants, the
// projection of a constant and the irradiance of a constant environment.
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "shadeops/sh/basis.h"
#include "shadeops/sh/irradiance.h"
#include "shadeops/sh/projection.h"
#include "shadeops/sh/sampling.h"
#include "tools/common/toolmain.h"

namespace {

using namespace shl;

struct BasisFact {
  int l, m;
  const char* closedForm;
  std::function<double(double, double, double)> value;
};

std::vector<BasisFact> BasisFacts() {
  const double pi = kPi;
  auto k = [pi](double num, double den) { return std::sqrt(num / (den * pi)); };
  return {
      {0, 0, "1/(2 sqrt(pi))", [=](double, double, double) { return 0.5 / std::sqrt(pi); }},
      {1, -1, "-sqrt(3/4pi) y", [=](double, double y, double) { return -k(3, 4) * y; }},
      {1, 0, "sqrt(3/4pi) z", [=](double, double, double z) { return k(3, 4) * z; }},
      {1, 1, "-sqrt(3/4pi) x", [=](double x, double, double) { return -k(3, 4) * x; }},
      {2, -2, "sqrt(15/4pi) xy", [=](double x, double y, double) { return k(15, 4) * x * y; }},
      {2, -1, "-sqrt(15/4pi) yz", [=](double, double y, double z) { return -k(15, 4) * y * z; }},
      {2, 0, "sqrt(5/16pi) (3z^2 - 1)",
       [=](double, double, double z) { return k(5, 16) * (3 * z * z - 1); }},
      {2, 1, "-sqrt(15/4pi) xz", [=](double x, double, double z) { return -k(15, 4) * x * z; }},
      {2, 2, "sqrt(15/16pi) (x^2 - y^2)",
       [=](double x, double y, double) { return k(15, 16) * (x * x - y * y); }},
      {3, -3, "-sqrt(35/32pi) y (3x^2 - y^2)",
       [=](double x, double y, double) { return -k(35, 32) * y * (3 * x * x - y * y); }},
      {3, -2, "sqrt(105/4pi) xyz", [=](double x, double y, double z) { return k(105, 4) * x * y * z; }},
      {3, -1, "-sqrt(21/32pi) y (5z^2 - 1)",
       [=](double, double y, double z) { return -k(21, 32) * y * (5 * z * z - 1); }},
      {3, 0, "sqrt(7/16pi) z (5z^2 - 3)",
       [=](double, double, double z) { return k(7, 16) * z * (5 * z * z - 3); }},
      {3, 1, "-sqrt(21/32pi) x (5z^2 - 1)",
       [=](double x, double, double z) { return -k(21, 32) * x * (5 * z * z - 1); }},
      {3, 2, "sqrt(105/16pi) z (x^2 - y^2)",
       [=](double x, double y, double z) { return k(105, 16) * z * (x * x - y * y); }},
      {3, 3, "-sqrt(35/32pi) x (x^2 - 3y^2)",
       [=](double x, double y, double) { return -k(35, 32) * x * (x * x - 3 * y * y); }},
  };
}

const char* kAhatForms[] = {"pi", "2pi/3", "pi/4", "0", "-pi/24", "0", "pi/64", "0", "-pi/128"};

}  // namespace

int main(int argc, char** argv) {
  shl::Tool tool("shfacts", "Print spherical-harmonic facts a user can check");
  bool json = false;
  tool.app().add_flag("--json", json, "print the facts as JSON instead of tables");
  return tool.Run(argc, argv, [&] {
    // A unit direction with short exact coordinates: 0.48^2 + 0.6^2 + 0.64^2 = 1.
    const DVec3 dir(0.48, 0.6, 0.64);
    double generic[16], fast[16];
    ShEvalGeneric(4, dir, generic);
    ShEvalFast(4, dir, fast);
    const auto facts = BasisFacts();

    auto constant = Require(ShProjectFunction(4, [](const DVec3&) { return 1.0; }));
    SampleOptions so;
    auto dirs = Require(GenerateSamples(32, 32, so));
    auto table = Require(ShBasisTable::Make(4, dirs, SampleWeight(SampleDomain::Sphere, dirs.size())));
    std::vector<float> ones(dirs.size(), 1.f), sampled(16);
    Require(ShProject(table, ones, sampled));
    // Constant radiance 1: L_00 = 2 sqrt(pi); E(n) = pi for every normal.
    float L[9] = {float(2 * std::sqrt(kPi)), 0, 0, 0, 0, 0, 0, 0, 0};
    const Mat4 m = ShIrradianceMatrix(L);
    const float eUp = ShIrradiance(m, Vec3(0, 0, 1)), eDir = ShIrradiance(m, Vec3(dir));

    if (json) {
      std::printf("{\n  \"convention\": \"thesis listing 4.1, Condon-Shortley phase, i = l(l+1)+m\",\n");
      std::printf("  \"direction\": [%.2f, %.2f, %.2f],\n  \"basis\": [\n", dir.x, dir.y, dir.z);
      for (size_t i = 0; i < facts.size(); ++i) {
        const BasisFact& f = facts[i];
        const int idx = ShIndex(f.l, f.m);
        std::printf("    {\"l\": %d, \"m\": %d, \"index\": %d, \"closed_form\": \"%s\", "
                    "\"closed_form_value\": %.9f, \"generic\": %.9f, \"fast\": %.9f}%s\n",
                    f.l, f.m, idx, f.closedForm, f.value(dir.x, dir.y, dir.z), generic[idx],
                    fast[idx], i + 1 < facts.size() ? "," : "");
      }
      std::printf("  ],\n  \"irradiance_factors\": [\n");
      for (int l = 0; l <= 8; ++l)
        std::printf("    {\"l\": %d, \"Ahat\": %.9f, \"closed_form\": \"%s\", \"A_eq28\": %.9f}%s\n", l,
                    ShIrradianceFactor(l), kAhatForms[l], ShClampedCosineCoefficient(l),
                    l < 8 ? "," : "");
      std::printf("  ],\n  \"constant_projection\": {\"expected\": %.9f, \"quadrature\": %.9f, "
                  "\"hammersley_32x32\": %.9f},\n",
                  2 * std::sqrt(kPi), constant[0], sampled[0]);
      std::printf("  \"constant_environment_irradiance\": {\"expected\": %.9f, \"up\": %.9f, "
                  "\"direction\": %.9f}\n}\n",
                  kPi, eUp, eDir);
      return 0;
    }

    std::printf("Real SH basis, thesis convention (listing 4.1: Condon-Shortley phase), index i = l(l+1)+m\n");
    std::printf("Values at the unit direction (x, y, z) = (%.2f, %.2f, %.2f)\n\n", dir.x, dir.y, dir.z);
    std::printf("  l  m   i  closed form                       closed-form     generic        fast\n");
    for (const BasisFact& f : facts) {
      const int idx = ShIndex(f.l, f.m);
      std::printf(" %2d %2d %3d  %-32s %12.8f %12.8f %12.8f\n", f.l, f.m, idx, f.closedForm,
                  f.value(dir.x, dir.y, dir.z), generic[idx], fast[idx]);
    }
    std::printf("\nClamped-cosine convolution (Ramamoorthi eq. 28/29): E_lm = Ahat_l L_lm, "
                "Ahat_l = sqrt(4pi/(2l+1)) A_l\n");
    std::printf("  l  Ahat_l        closed form   A_l (eq. 28)\n");
    for (int l = 0; l <= 8; ++l)
      std::printf(" %2d  %12.8f  %-12s  %12.8f\n", l, ShIrradianceFactor(l), kAhatForms[l],
                  ShClampedCosineCoefficient(l));
    std::printf("\nProjection of the constant function 1 (only coefficient 0 is non-zero):\n");
    std::printf("  expected 2 sqrt(pi) = %.8f   quadrature %.8f   Hammersley 32x32 %.8f\n",
                2 * std::sqrt(kPi), constant[0], sampled[0]);
    double maxRest = 0;
    for (int i = 1; i < 16; ++i) maxRest = std::max(maxRest, std::abs(constant[i]));
    std::printf("  largest other coefficient (quadrature): %.1e\n", maxRest);
    std::printf("\nIrradiance of a constant environment of radiance 1 (E = pi for every normal):\n");
    std::printf("  expected %.8f   E(+z) %.8f   E(direction above) %.8f   (n^T M n, eq. 31)\n", kPi,
                eUp, eDir);
    return 0;
  });
}
