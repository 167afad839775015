/* shBake: pass 1 of the SH pipeline (thesis appendix C.1). Samples the
 * visibility over the whole sphere around each point with gather(), projects
 * it onto 4 bands of spherical harmonics (16 coefficients, eq. 2.13 with
 * solid angle 4 pi / N per sample) and bakes them into a point cloud with
 * channels coeff_00 .. coeff_15. Ci shows the unoccluded fraction.
 * The directions are those gather() returns in "current" space, so the
 * coefficients live in the camera space of this pass; shRelight moves its
 * lights there with getWorld2Eye().
 *   Filename   output point cloud ("" bakes nothing)
 *   Samples    Samples x Samples rays per point (the thesis uses 16)
 *   Bias       ray offset (gather "bias")
 *   Diffuse    1: bake the shadowed diffuse transfer V max(N.w, 0) over the
 *              hemisphere (solid angle 2 pi / N per sample) instead of the
 *              visibility V over the sphere; its dot with an environment's
 *              SH is the shadowed irradiance (shRelightEnv, shbake
 *              --transfer diffuse)
 */
plugin "shadeop_sh";

surface shBake(string Filename = ""; float Samples = 16; float Bias = 0.1; uniform float Diffuse = 0;)
{
    normal Nn = normalize(N);
    uniform float nrays = Samples * Samples;
    uniform float factor = 4 * PI / nrays;
    float coeffs[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    float hits = 0;
    vector dir = 0;

    if (Diffuse == 0) {
        gather("illuminance", P, Nn, PI, nrays, "distribution", "uniform", "bias", Bias,
               "ray:direction", dir) {
            /* occluded: contributes nothing to the visibility function */
            hits += 1;
        } else {
            /* unoccluded: coeffs[i] += factor * Y_i(dir) */
            shProject(coeffs, normalize(dir), factor);
        }
    } else {
        /* the hemisphere around N, each unoccluded direction weighted by its cosine */
        uniform float hemisphereFactor = 2 * PI / nrays;
        gather("illuminance", P, Nn, PI / 2, nrays, "distribution", "uniform", "bias", Bias,
               "ray:direction", dir) {
            hits += 1;
        } else {
            vector w = normalize(dir);
            shProject(coeffs, w, hemisphereFactor * max(0, Nn . w));
        }
    }

    Ci = 1 - hits / nrays;
    Oi = Os;

    if (Filename != "")
        bake3d(Filename, "coeff_00,coeff_01,coeff_02,coeff_03,coeff_04,coeff_05,coeff_06,coeff_07,coeff_08,coeff_09,coeff_10,coeff_11,coeff_12,coeff_13,coeff_14,coeff_15",
               P, Nn,
               "coeff_00", coeffs[0], "coeff_01", coeffs[1], "coeff_02", coeffs[2],
               "coeff_03", coeffs[3], "coeff_04", coeffs[4], "coeff_05", coeffs[5],
               "coeff_06", coeffs[6], "coeff_07", coeffs[7], "coeff_08", coeffs[8],
               "coeff_09", coeffs[9], "coeff_10", coeffs[10], "coeff_11", coeffs[11],
               "coeff_12", coeffs[12], "coeff_13", coeffs[13], "coeff_14", coeffs[14],
               "coeff_15", coeffs[15],
               "interpolate", 1);
}
