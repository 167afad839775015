#!/usr/bin/env python3
"""Generates shadeops/sh/basis_poly.h: the fast SH evaluator as Cartesian
polynomials for 1..8 bands, in the sign convention of the thesis (listing 4.1,
Condon-Shortley phase).

For m >= 0, Y_l^{+-m} = N_lm * Q_l^m(z) * {Re, Im}((x + i y)^m) where
Q_l^m(z) = P_l^m(z) / sin^m(theta) is a polynomial in z (Condon-Shortley sign
included), emitted as its three-term recurrence with folded constants, and
N_lm = sqrt(2) K(l, m) for m > 0, K(l, 0) for m = 0 (listing 4.2). The
constants are computed with 60-digit decimals and printed with repr(float),
so the output is reproducible bit for bit.

Usage: python3 gen_basis.py > basis_poly.h
"""
from decimal import Decimal, getcontext
from fractions import Fraction
from math import factorial
import sys

getcontext().prec = 60
MAX_BANDS = 8
HORNER_MAX = 3  # highest polynomial degree l-m evaluated by Horner


def legendre_q(l, m):
    """Coefficients (index = power of z) of P_l^m(z) / (1-z^2)^(m/2)."""
    # P_m^m = (-1)^m (2m-1)!! (1-z^2)^(m/2)
    dfact = 1
    for i in range(1, 2 * m, 2):
        dfact *= i
    pmm = [Fraction((-1) ** m * dfact)]
    if l == m:
        return pmm
    pmp1 = [Fraction(0), (2 * m + 1) * pmm[0]]  # z (2m+1) P_m^m
    if l == m + 1:
        return pmp1
    for ll in range(m + 2, l + 1):
        # P_ll = ((2ll-1) z P_{ll-1} - (ll+m-1) P_{ll-2}) / (ll-m)
        new = [Fraction(0)] * (len(pmp1) + 1)
        for i, c in enumerate(pmp1):
            new[i + 1] += (2 * ll - 1) * c
        for i, c in enumerate(pmm):
            new[i] -= (ll + m - 1) * c
        new = [c / (ll - m) for c in new]
        pmm, pmp1 = pmp1, new
    return pmp1


def norm(l, m):
    """sqrt(2) K(l,m) for m > 0, K(l,0) for m == 0, as a Decimal."""
    pi = Decimal("3.14159265358979323846264338327950288419716939937510582097494")
    k2 = Decimal((2 * l + 1) * factorial(l - m)) / (4 * pi * factorial(l + m))
    if m > 0:
        k2 *= 2
    return k2.sqrt()


def lit(v):
    r = repr(float(v))
    return r if ("e" in r or "." in r) else r + ".0"


def emit_function(bands):
    lines = []
    lines.append("template <typename T, int S = 1>")
    lines.append("SHL_SH_INLINE void ShPoly%d(T x, T y, T z, T* SHL_SH_RESTRICT out) {" % bands)
    if bands > 2:
        lines.append("  const T z2 = z * z;")
    if bands > 1:
        lines.append("  T c1 = x, s1 = y;")
    for m in range(bands):
        if m >= 2:
            lines.append("  const T c%d = x * c%d - y * s%d;" % (m, m - 1, m - 1))
            lines.append("  const T s%d = x * s%d + y * c%d;" % (m, m - 1, m - 1))
        # Q_m^m is a constant; Q_{m+1}^m = z (2m+1) Q_m^m. Low degrees are
        # expanded polynomials in z^2 (Horner); from degree HORNER_MAX+1 on the
        # three-term recurrence Q_l^m = a_lm z Q_{l-1}^m - b_lm Q_{l-2}^m with
        # folded constants takes over, because expanded Legendre polynomials
        # of high degree cancel badly in float near the poles.
        for l in range(m, bands):
            name = "q%d_%d" % (l, m)
            if 2 <= l - m <= HORNER_MAX:
                q = legendre_q(l, m)
                n = norm(l, m)
                odd = (l - m) % 2
                cs = [Decimal(q[i].numerator) / Decimal(q[i].denominator) * n
                      for i in range(odd, len(q), 2)]
                poly = "T(%s)" % lit(cs[-1])
                for c in reversed(cs[:-1]):
                    poly = "(%s * z2 + T(%s))" % (poly, lit(c))
                if odd:
                    poly = "z * " + poly
                lines.append("  const T %s = %s;" % (name, poly))
            elif l == m:
                q = legendre_q(l, m)
                lines.append("  const T %s = T(%s);" % (name, lit(Decimal(q[0].numerator) * norm(l, m))))
            elif l == m + 1:
                ratio = Decimal(2 * m + 1) * norm(l, m)
                lines.append("  const T %s = T(%s) * z;" % (name, lit(ratio * Decimal(legendre_q(m, m)[0].numerator))))
            else:
                # P_l = ((2l-1) z P_{l-1} - (l+m-1) P_{l-2}) / (l-m), rescaled by N_lm.
                a = Decimal(2 * l - 1) / (l - m) * norm(l, m) / norm(l - 1, m)
                b = Decimal(l + m - 1) / (l - m) * norm(l, m) / norm(l - 2, m)
                if l == m + 2:
                    # Q_{l-2} is the constant Q_m^m: fold it.
                    c = b * Decimal(legendre_q(m, m)[0].numerator) * norm(m, m)
                    lines.append("  const T %s = T(%s) * z * q%d_%d - T(%s);" % (name, lit(a), l - 1, m, lit(c)))
                else:
                    lines.append("  const T %s = T(%s) * z * q%d_%d - T(%s) * q%d_%d;" % (name, lit(a), l - 1, m, lit(b), l - 2, m))
            if m == 0:
                lines.append("  out[%d * S] = %s;" % (l * (l + 1), name))
            else:
                lines.append("  out[%d * S] = %s * c%d;" % (l * (l + 1) + m, name, m))
                lines.append("  out[%d * S] = %s * s%d;" % (l * (l + 1) - m, name, m))
    if bands == 1:
        lines.append("  (void)x; (void)y; (void)z;")
    elif bands == 2:
        lines.append("  (void)c1; (void)s1;")
    lines.append("}")
    return "\n".join(lines)


def main():
    out = []
    out.append("// GENERATED by shadeops/sh/gen_basis.py -- do not edit; regenerate with")
    out.append("//   python3 shadeops/sh/gen_basis.py > shadeops/sh/basis_poly.h")
    out.append("// ShPolyB<T, S>(x, y, z, out) writes the B*B real SH values of unit")
    out.append("// direction (x, y, z) to out[i * S] in ShIndex order, thesis convention")
    out.append("// (Condon-Shortley phase). Internal to shl_sh; use basis.h.")
    out.append("#pragma once")
    out.append("")
    out.append("#if defined(__GNUC__)")
    out.append("#define SHL_SH_INLINE inline __attribute__((always_inline))")
    out.append("#define SHL_SH_RESTRICT __restrict__")
    out.append("#else")
    out.append("#define SHL_SH_INLINE inline")
    out.append("#define SHL_SH_RESTRICT")
    out.append("#endif")
    out.append("")
    out.append("namespace shl::detail {")
    out.append("")
    for b in range(1, MAX_BANDS + 1):
        out.append(emit_function(b))
        out.append("")
    out.append("}  // namespace shl::detail")
    sys.stdout.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
