// Links the installed SH library and checks one value of the thesis' basis:
// Y_1^1 at +x is -sqrt(3/(4 pi)) (Condon-Shortley phase).
#include <cmath>
#include <cstdio>

#include "shadeops/sh/basis.h"

int main() {
  float y[4];
  shl::ShEvalFast(2, shl::Vec3(1, 0, 0), y);
  const double expected = -std::sqrt(3.0 / (4.0 * 3.14159265358979323846));
  if (std::abs(y[shl::ShIndex(1, 1)] - expected) > 1e-6) {
    std::printf("Y_1^1(+x) = %g, expected %g\n", y[shl::ShIndex(1, 1)], expected);
    return 1;
  }
  std::printf("installed shlight works: Y_1^1(+x) = %.6f\n", y[shl::ShIndex(1, 1)]);
  return 0;
}
