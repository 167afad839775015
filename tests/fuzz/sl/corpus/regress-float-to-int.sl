/* Shader values that have no int value (inf, NaN, > 2^31) reaching integer
   conversions: component and matrix indices, printf %d, the noise lattice,
   hsv hues, constant array stores. None may be undefined behaviour. */
surface regress(float big = 1e30; float inf = 1e39)
{
    float nan = inf - inf;
    float a[2] = {1, 2};
    point p = point(big, -big, inf);
    float x = comp(p, big) + comp(p, -big) + comp(p, nan);
    setcomp(p, inf, 1);
    matrix m = 1;
    x += comp(m, big, -inf) + comp(m, nan, 2);
    setcomp(m, inf, nan, 3);
    x += noise(big) + noise(p) + noise(p, inf) + cellnoise(p) + cellnoise(-big) + pnoise(p, p);
    color c = color "hsv" (inf, 1, 1) + color "hsv" (nan, 1, 1) + color "hsl" (inf, 1, 0.5);
    printf("%d %d %d\n", big, -inf, nan);
    Ci = c * x + (format("%d", inf) == "" ? 1 : 0);
}
