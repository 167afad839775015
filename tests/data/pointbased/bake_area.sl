/* The bake pass of point-based occlusion and colour bleeding: one disk per
 * micropolygon ("interpolate" 1) with its area and the light leaving it. */
surface bake_area(string filename = "area.ptc"; float Kd = 1;) {
  normal Nn = normalize(N);
  color radiosity = Kd * Cs * diffuse(Nn);
  bake3d(filename, "_area,_radiosity", P, Nn, "interpolate", 1, "_area", area(P), "_radiosity", radiosity);
  Ci = radiosity * Os;
  Oi = Os;
}
