/* Relight-pass shader in the style of thesis listing C.2. */
plugin "shadeop_sh";

float getSHOcclusion(string Filename; vector Ln)
{
    float coeff[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    extern normal N;
    extern point P;
    normal Nn = normalize(N);
    texture3d(Filename, P, Nn,
              "coeff_00", coeff[0], "coeff_01", coeff[1], "coeff_02", coeff[2],
              "coeff_03", coeff[3], "coeff_04", coeff[4], "coeff_05", coeff[5],
              "coeff_06", coeff[6], "coeff_07", coeff[7], "coeff_08", coeff[8],
              "coeff_09", coeff[9], "coeff_10", coeff[10], "coeff_11", coeff[11],
              "coeff_12", coeff[12], "coeff_13", coeff[13], "coeff_14", coeff[14],
              "coeff_15", coeff[15]);
    return shOcclusion(coeff, Ln);
}

surface relight_style(string InPointCloud = ""; string OutPointCloud = "")
{
    normal Nn = normalize(N);
    vector mylight = 0;
    illuminance(P, Nn, PI / 2)
        mylight = normalize(L);
    vector __Ln;
    matrix bakeCam = getWorld2Eye(InPointCloud);
    __Ln = vtransform("world", mylight);
    __Ln = vtransform(bakeCam, __Ln);
    __Ln = normalize(__Ln);
    float unoccluded = getSHOcclusion(InPointCloud, __Ln);
    Ci = unoccluded;
    bake3d(OutPointCloud, "unoccluded", P, Nn, "unoccluded", unoccluded, "interpolate", 1);
}
