// A faithful transcription of the thesis' listings 4.1-4.5 (Kranzler 2011,
// after Green 2003): the per-(l, m) evaluation with factorials and the
// associated Legendre recurrence with the Condon-Shortley phase. It is the
// REFERENCE the tests compare against and the BASELINE of bench_sh; the
// library never uses it.
#pragma once

#include <cmath>

namespace shl::thesis {

inline double Factorial(int x) {  // listing 4.3
  const int nPrecomputed = 13;
  static const double precomputed[nPrecomputed] = {
      1.0, 1.0, 2.0, 6.0, 24.0, 120.0, 720.0, 5040.0, 40320.0, 362880.0, 3628800.0,
      39916800.0, 479001600.0};
  if (x < nPrecomputed) return precomputed[x];
  double result = precomputed[nPrecomputed - 1];
  for (int i = nPrecomputed; i <= x; ++i) result *= i;
  return result;
}

inline double K(int l, int m) {  // listing 4.2
  return std::sqrt(((2.0 * l + 1.0) * Factorial(l - m)) / (4.0 * M_PI * Factorial(l + m)));
}

inline double Legendre(int l, int m, double x) {  // listings 4.4 and 4.5
  double pmm = 1.0;
  if (m > 0) {
    const double somx2 = std::sqrt(1.0 - x * x);
    double fact = 1.0;
    for (int i = 1; i <= m; ++i) {
      pmm *= (-fact) * somx2;
      fact += 2.0;
    }
  }
  if (l == m) return pmm;
  double pmp1 = x * (2.0 * m + 1.0) * pmm;
  if (l == m + 1) return pmp1;
  double plm = 0.0;
  for (int ll = m + 2; ll <= l; ++ll) {
    plm = ((2.0 * ll - 1.0) * x * pmp1 - (ll + m - 1.0) * pmm) / (ll - m);
    pmm = pmp1;
    pmp1 = plm;
  }
  return plm;
}

inline double SphericalHarmonic(int l, int m, double theta, double phi) {  // listing 4.1
  const double sqrt2 = std::sqrt(2.0);
  if (m > 0) return sqrt2 * K(l, m) * std::cos(m * phi) * Legendre(l, m, std::cos(theta));
  if (m == 0) return K(l, 0) * Legendre(l, 0, std::cos(theta));
  return sqrt2 * K(l, -m) * std::sin(-m * phi) * Legendre(l, -m, std::cos(theta));
}

}  // namespace shl::thesis
