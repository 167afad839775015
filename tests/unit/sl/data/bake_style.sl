/* Bake-pass shader in the style of thesis listing C.1: sample visibility with
   gather, project it onto 16 SH coefficients, bake them to a point cloud. */
#include "common.h"
plugin "shadeop_sh";

surface bake_style(string Filename = "")
{
    normal Nn = normalize(N);
    normal nworld = normalize(ntransform("current", "world", N));
    point pworld = transform("current", "world", P);
    vector dir_sample = 0;

    uniform float Samples = SAMPLES;
    float Theta[Samples * Samples];
    float Phi[Samples * Samples];
    uniform float Lbands = 3;
    uniform float n_coeffs = (Lbands + 1) * (Lbands + 1);
    float coeffs[n_coeffs];
    float fSample[Samples * Samples];
    float i = 0, hits = 0, l = 0, m = 0;
    float l_array[n_coeffs];
    float m_array[n_coeffs];

    for (l = 0; l <= Lbands; l += 1)
        for (m = -l; m <= l; m += 1) {
            float index = l * (l + 1) + m;
            l_array[index] = l;
            m_array[index] = m;
        }

    gather("illuminance", P, Nn, PI, Samples * Samples, "distribution", "uniform",
           "bias", 0.1, "ray:direction", dir_sample) {
        fSample[i] = 0;
        hits += 1;
        i += 1;
    } else {
        dir_sample = normalize(dir_sample);
        Theta[i] = acos(dir_sample[2]);
        Phi[i] = atan(dir_sample[1], dir_sample[0]);
        fSample[i] = 1;
        i += 1;
    }

    uniform float n_index = 0;
    float factor = 4 * PI / (Samples * Samples);
    for (n_index = 0; n_index < n_coeffs; n_index += 1) {
        coeffs[n_index] = 0;
        for (i = 0; i < Samples * Samples; i += 1)
            if (fSample[i] > 0)
                coeffs[n_index] += shadeop_SH(l_array[n_index], m_array[n_index], Theta[i], Phi[i]);
        coeffs[n_index] *= factor;
    }

    if (Filename != "")
        bake3d(Filename, "coeff_00,coeff_01,coeff_02,coeff_03,coeff_04,coeff_05,coeff_06,coeff_07,"
               "coeff_08,coeff_09,coeff_10,coeff_11,coeff_12,coeff_13,coeff_14,coeff_15", P, Nn,
               "coeff_00", coeffs[0], "coeff_01", coeffs[1], "coeff_02", coeffs[2],
               "coeff_03", coeffs[3], "coeff_04", coeffs[4], "coeff_05", coeffs[5],
               "coeff_06", coeffs[6], "coeff_07", coeffs[7], "coeff_08", coeffs[8],
               "coeff_09", coeffs[9], "coeff_10", coeffs[10], "coeff_11", coeffs[11],
               "coeff_12", coeffs[12], "coeff_13", coeffs[13], "coeff_14", coeffs[14],
               "coeff_15", coeffs[15], "interpolate", 1);
    Ci = 1 - hits / (Samples * Samples);
}
