/* The bake pass of point-based occlusion and colour bleeding: one disk per
 * micropolygon ("interpolate" 1) with its area and the light leaving it,
 * for occlusion()/indirectdiffuse() with "pointbased" 1 and "filename"
 * set to the same file (tests/data/pointbased has a pair of passes). Render
 * it with Hider "hidden" "int occlusionculling" [0] so hidden surfaces are
 * baked too. */
surface bake_area(string filename = "area.ptc"; float Kd = 1;) {
  normal Nn = normalize(N);
  color radiosity = Kd * Cs * diffuse(Nn);
  bake3d(filename, "_area,_radiosity", P, Nn, "interpolate", 1, "_area", area(P), "_radiosity", radiosity);
  Ci = radiosity * Os;
  Oi = Os;
}
