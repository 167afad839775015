float f(float a; output float b) { b = a; if (a > 1) return 2; return a; }
surface c(float K = 1; output varying float o = 0) {
  float i, j = 0, arr[4] = {1, 2, 3, 4};
  for (i = 0; i < 4; i += 1) { if (s > i) break; while (j < i) { j += 1; if (j == 2) continue; } }
  o = f(s, j) + arr[mod(i, 4)] + (s > 0.5 ? 1 : 0);
  color c = color "hsv" (s, 1, 1); point p = point "shader" (1, 2, 3);
  illuminance("", P, N, PI / 2) { Ci += Cl * diffuse(normalize(N)); }
  Ci += c * noise(p) + ctransform("xyz", c);
}
light l() { solar(vector(0, 0, 1), 0.1) Cl = 1; illuminate(point 0) { Cl = 2; } }
