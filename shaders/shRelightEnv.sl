/* shRelightEnv: pass 2 of the SH pipeline for a light that comes from every
 * direction (a lat-long HDR map or SH coefficients, shpass' light types
 * "latlong" and "sh"). Reads the baked transfer coefficients and dots them
 * with the light's RGB coefficients, given in the camera space of the bake
 * (shpass projects and turns them, as shrelight does):
 *   irradiance = sum_i c_i L_i
 * which for a diffuse-transfer bake (shBake "Diffuse" 1) is the shadowed
 * irradiance. The result goes to Ci and is baked with the colour channel
 * "irradiance" (shrelight's name for the same quantity).
 *   InPointCloud    the point cloud of shBake (coeff_00 .. coeff_15)
 *   OutPointCloud   the relit point cloud to write
 *   LightSH         the light's 16 RGB coefficients in the bake's camera space
 */
plugin "shadeop_sh";

surface shRelightEnv(string InPointCloud = ""; string OutPointCloud = "";
                     uniform color LightSH[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};)
{
    normal Nn = normalize(N);
    float coeff[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    texture3d(InPointCloud, P, Nn,
              "coeff_00", coeff[0], "coeff_01", coeff[1], "coeff_02", coeff[2],
              "coeff_03", coeff[3], "coeff_04", coeff[4], "coeff_05", coeff[5],
              "coeff_06", coeff[6], "coeff_07", coeff[7], "coeff_08", coeff[8],
              "coeff_09", coeff[9], "coeff_10", coeff[10], "coeff_11", coeff[11],
              "coeff_12", coeff[12], "coeff_13", coeff[13], "coeff_14", coeff[14],
              "coeff_15", coeff[15]);
    color irradiance = 0;
    uniform float i;
    for (i = 0; i < 16; i += 1)
        irradiance += coeff[i] * LightSH[i];
    Ci = irradiance;
    Oi = Os;

    if (OutPointCloud != "")
        bake3d(OutPointCloud, "irradiance", P, Nn, "irradiance", irradiance, "interpolate", 1);
}
