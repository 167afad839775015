/* shRelight: pass 2 of the SH pipeline (thesis appendix C.2). Reads the
 * baked visibility coefficients, takes the direction towards the (one)
 * light, moves it into the camera space of the bake pass (the world2eye
 * matrix stored in the baked point cloud) and evaluates the visibility in
 * that direction (eq. 3.20 with the light as a delta function). The result
 * goes to Ci and is baked into a point cloud with the channel "unoccluded".
 *   InPointCloud    the point cloud of shBake (coeff_00 .. coeff_15)
 *   OutPointCloud   the relit point cloud to write
 */
plugin "shadeop_sh";

float getSHOcclusion(string Filename; vector Ln)
{
    extern normal N;
    extern point P;
    float coeff[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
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

surface shRelight(string InPointCloud = ""; string OutPointCloud = "";)
{
    normal Nn = normalize(N);
    vector towardsLight = 0;
    illuminance(P, Nn, PI / 2)
        towardsLight = normalize(L);

    /* current -> world -> camera space of the bake */
    uniform matrix bakeCam = getWorld2Eye(InPointCloud);
    vector __Ln = vtransform("world", towardsLight);
    __Ln = normalize(vtransform(bakeCam, __Ln));

    float unoccluded = getSHOcclusion(InPointCloud, __Ln);
    Ci = unoccluded;
    Oi = Os;

    if (OutPointCloud != "")
        bake3d(OutPointCloud, "unoccluded", P, Nn, "unoccluded", unoccluded, "interpolate", 1);
}
