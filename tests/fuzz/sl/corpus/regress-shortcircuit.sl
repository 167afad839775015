surface regress3(float k = 0; output varying float x = 0)
{
    uniform float a[3] = {10, 20, 30};
    x = s < 3 && a[s] > 15 || (k > 0 ? a[k + 9] : s > 1e39);
    Ci = (x && (x = 2)) ? color(1) : (x = 3);
    Oi = 1 ? x : s;
}
