float f0(float v) { return v; }
float f1(float v) { return f0(v) + 1; }
float f2(float v) { return f1(v) + 1; }
float f3(float v) { return f2(v) + 1; }
float f4(float v) { return f3(v) + 1; }
float f5(float v) { return f4(v) + 1; }
float f6(float v) { return f5(v) + 1; }
float f7(float v) { return f6(v) + 1; }
float f8(float v) { return f7(v) + 1; }
float f9(float v) { return f8(v) + 1; }
surface chain() { Ci = f9(s); }
