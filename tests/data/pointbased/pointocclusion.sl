/* The occlusion pass: ambient occlusion (red) and colour bleeding (green:
 * the green part of the indirect light) from the baked cloud, or the same
 * occlusion ray traced ("pointbased" 0) for comparison. */
surface pointocclusion(string filename = "area.ptc"; float pointbased = 1; float maxsolidangle = 0.05;
                       float samples = 256; string hitsides = "both"; float maxvariation = 0.02;) {
  normal Nn = normalize(N);
  float occ = 0;
  color indirect = 0;
  if (pointbased != 0) {
    occ = occlusion(P, Nn, samples, "pointbased", 1, "filename", filename, "maxsolidangle", maxsolidangle,
                    "hitsides", hitsides, "maxvariation", maxvariation);
    indirect = indirectdiffuse(P, Nn, samples, "pointbased", 1, "filename", filename,
                               "maxsolidangle", maxsolidangle, "hitsides", hitsides, "maxvariation", maxvariation);
  } else {
    occ = occlusion(P, Nn, samples);
  }
  Ci = color(occ, comp(indirect, 1), 0);
  Oi = 1;
}
