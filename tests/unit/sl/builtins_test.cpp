// Every implemented built-in against a reference value computed in C++.
#include <cmath>

#include <gtest/gtest.h>

#include "renderer/sl/builtins.h"
#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"

namespace shl::sl {
namespace {

// Evaluates `expr` in a surface shader with varying s = 0.25 (so nothing is
// folded at compile time when the expression uses s).
std::vector<float> Eval(const std::string& decl, const std::string& type, const std::string& expr,
                        std::string* error = nullptr) {
  std::string src = "surface t(output varying " + type + " r = 0) { float x = s; " + decl + " r = " + expr + "; }";
  auto p = CompileShader("b.sl", src);
  if (!p) {
    if (error) *error = p.message();
    else ADD_FAILURE() << p.message();
    return {};
  }
  Shader sh(std::make_shared<Program>(*p));
  sh.SetGrid(1);
  float s = 0.25f;
  EXPECT_TRUE(sh.SetGlobal("s", &s).ok());
  float I[3] = {0, 0, -1}, N[3] = {0, 0.6f, 0.8f}, P[3] = {1, 2, 3};
  EXPECT_TRUE(sh.SetGlobal("I", I).ok());
  EXPECT_TRUE(sh.SetGlobal("N", N).ok());
  EXPECT_TRUE(sh.SetGlobal("P", P).ok());
  Status st = sh.Run();
  if (!st.ok()) {
    if (error) *error = st.message();
    else ADD_FAILURE() << st.message();
    return {};
  }
  int comps = 1;
  const float* v = sh.Value("r", &comps);
  return std::vector<float>(v, v + comps);
}

float F(const std::string& expr, const std::string& decl = "") {
  auto v = Eval(decl, "float", expr);
  return v.empty() ? NAN : v[0];
}
Vec3 T(const std::string& expr, const std::string& decl = "", const std::string& type = "vector") {
  auto v = Eval(decl, type, expr);
  return v.size() < 3 ? Vec3(NAN) : Vec3(v[0], v[1], v[2]);
}

TEST(Builtins, Math) {
  const float x = 0.25f;
  EXPECT_FLOAT_EQ(F("radians(x * 720)"), float(kPi));
  EXPECT_FLOAT_EQ(F("degrees(x)"), x * float(180 / kPi));
  EXPECT_FLOAT_EQ(F("sin(x)"), std::sin(x));
  EXPECT_FLOAT_EQ(F("cos(x)"), std::cos(x));
  EXPECT_FLOAT_EQ(F("tan(x)"), std::tan(x));
  EXPECT_FLOAT_EQ(F("asin(x)"), std::asin(x));
  EXPECT_FLOAT_EQ(F("acos(x)"), std::acos(x));
  EXPECT_FLOAT_EQ(F("acos(x * 8)"), 0.f);  // clamped to the domain
  EXPECT_FLOAT_EQ(F("atan(x)"), std::atan(x));
  EXPECT_FLOAT_EQ(F("atan(x, -1)"), std::atan2(x, -1.f));
  EXPECT_FLOAT_EQ(F("pow(x, 3)"), x * x * x);
  EXPECT_FLOAT_EQ(F("exp(x)"), std::exp(x));
  EXPECT_FLOAT_EQ(F("sqrt(x)"), 0.5f);
  EXPECT_FLOAT_EQ(F("inversesqrt(x)"), 2.f);
  EXPECT_FLOAT_EQ(F("log(x)"), std::log(x));
  EXPECT_FLOAT_EQ(F("log(x, 2)"), -2.f);
  EXPECT_FLOAT_EQ(F("mod(-x, 1)"), 0.75f);
  EXPECT_FLOAT_EQ(F("abs(-x)"), x);
  EXPECT_FLOAT_EQ(F("sign(-x)"), -1.f);
  EXPECT_FLOAT_EQ(F("floor(x + 1.5)"), 1.f);
  EXPECT_FLOAT_EQ(F("ceil(x)"), 1.f);
  EXPECT_FLOAT_EQ(F("round(x + 0.5)"), 1.f);
  EXPECT_FLOAT_EQ(F("min(x, 0.1)"), 0.1f);
  EXPECT_FLOAT_EQ(F("max(x, 0.1)"), x);
  EXPECT_FLOAT_EQ(F("clamp(x, 0.3, 0.4)"), 0.3f);
  EXPECT_FLOAT_EQ(F("mix(2, 4, x)"), 2.5f);
  EXPECT_FLOAT_EQ(F("step(0.3, x)"), 0.f);
  EXPECT_FLOAT_EQ(F("smoothstep(0, 1, x)"), x * x * (3 - 2 * x));
  EXPECT_FLOAT_EQ(F("filterstep(0.2, x)"), 1.f);
  Vec3 m = T("mix(color(0, 0, 0), color(1, 2, 4), x)", "", "color");
  EXPECT_FLOAT_EQ(m.z, 1.f);
  Vec3 c = T("clamp(vector(x * 8, -1, 0.5), vector 0, vector 1)");
  EXPECT_EQ(c, Vec3(1, 0, 0.5f));
}

TEST(Builtins, Geometric) {
  Vec3 n = T("normalize(vector(3 * x * 4, 0, 4))");
  EXPECT_FLOAT_EQ(n.x, 0.6f);
  EXPECT_FLOAT_EQ(n.z, 0.8f);
  EXPECT_FLOAT_EQ(F("length(vector(3, 4, 0) * x * 4)"), 5.f);
  EXPECT_FLOAT_EQ(F("distance(point(x, 0, 0), point(x, 3, 4))"), 5.f);
  EXPECT_FLOAT_EQ(F("xcomp(P) + ycomp(P) * 10 + zcomp(P) * 100"), 321.f);
  EXPECT_FLOAT_EQ(F("comp(P, 2)"), 3.f);
  EXPECT_FLOAT_EQ(F("ptlined(point(0, 0, 0), point(2, 0, 0), point(1, x, 0))"), 0.25f);
  // faceforward flips N to face against I: I = (0,0,-1), N = (0,.6,.8) already faces the viewer.
  EXPECT_FLOAT_EQ(T("faceforward(N, I)").z, 0.8f);
  EXPECT_FLOAT_EQ(T("faceforward(-N, I)").z, 0.8f);
  Vec3 r = T("reflect(vector(1, -1, 0), vector(0, 1, 0))");
  EXPECT_EQ(r, Vec3(1, 1, 0));
  // Refraction from air into glass at normal incidence goes straight through.
  Vec3 t = T("refract(vector(0, 0, -1), vector(0, 0, 1), 1 / 1.5)");
  EXPECT_NEAR(t.z, -1.f, 1e-6);
  // Snell: sin(out) = eta sin(in).
  Vec3 t2 = T("refract(normalize(vector(1, 0, -1)), vector(0, 0, 1), 0.5)");
  EXPECT_NEAR(t2.x, 0.5f * std::sqrt(0.5f), 1e-6);
  // Fresnel at normal incidence: ((n-1)/(n+1))^2 = 0.04 for n = 1.5.
  EXPECT_NEAR(F("Kr", "float Kr, Kt; fresnel(vector(0, 0, -1), vector(0, 0, 1), 1 / 1.5, Kr, Kt);"), 0.04f, 1e-4);
  EXPECT_NEAR(F("Kt", "float Kr, Kt; fresnel(vector(0, 0, -1), vector(0, 0, 1), 1 / 1.5, Kr, Kt);"), 0.96f, 1e-4);
  EXPECT_FLOAT_EQ(F("specularbrdf(vector(0, 0, 1), normal(0, 0, 1), vector(0, 0, 1), x)"), 1.f);
  Vec3 s = T("v", "vector v = vector(1, 2, 3); setxcomp(v, 7); setcomp(v, 2, x);");
  EXPECT_EQ(s, Vec3(7, 2, 0.25f));
  EXPECT_FLOAT_EQ(F("depth(P)"), 3.f);
}

TEST(Builtins, ColourSpaces) {
  Vec3 c = T("ctransform(\"hsv\", color(1, 0, 0) * x * 4)", "", "color");
  EXPECT_EQ(c, Vec3(0, 1, 1));
  Vec3 g = T("color \"hsl\" (1 / 3, 1, 0.5 * x * 4)", "", "color");
  EXPECT_NEAR(g.x, 0, 1e-6);
  EXPECT_NEAR(g.y, 1, 1e-6);
  Vec3 y = T("ctransform(\"rgb\", \"xyz\", color(1, 1, 1) * x * 4)", "", "color");
  EXPECT_NEAR(y.y, 1.0, 1e-4);  // white has luminance Y = 1
  Vec3 back = T("ctransform(\"xyz\", \"rgb\", ctransform(\"rgb\", \"xyz\", color(0.2, 0.4, x)))", "", "color");
  EXPECT_NEAR(back.z, 0.25f, 1e-4);
  std::string err;
  Eval("", "color", "ctransform(\"nope\", color(x))", &err);
  EXPECT_NE(err.find("unknown colour space 'nope'"), std::string::npos) << err;
}

TEST(Builtins, Matrices) {
  EXPECT_FLOAT_EQ(F("comp(m, 3, 0)", "matrix m = translate(matrix 1, vector(x, 2, 3));"), 0.25f);
  EXPECT_FLOAT_EQ(F("determinant(scale(matrix 1, point(2, 3, x)))"), 1.5f);
  EXPECT_FLOAT_EQ(F("comp(m, 1, 2)", "matrix m = matrix 1; setcomp(m, 1, 2, x);"), 0.25f);
  EXPECT_FLOAT_EQ(F("comp(m * (1 / m), 0, 0)", "matrix m = (2,0,0,0, 0,x,0,0, 0,0,1,0, 0,0,0,1);"), 1.f);
  // transform with a matrix: rotation by 90 degrees about z takes x to y.
  Vec3 p = T("transform(rotate(matrix 1, PI / 2, vector(0, 0, 1)), point(x, 0, 0))", "", "point");
  EXPECT_NEAR(p.x, 0, 1e-6);
  EXPECT_NEAR(p.y, 0.25f, 1e-6);
  EXPECT_FLOAT_EQ(F("m == matrix 1 ? 1 : 0", "matrix m = matrix 1;"), 1.f);
}

TEST(Builtins, Noise) {
  // Gradient noise: 0.5 at lattice points, within [0, 1], smooth, deterministic.
  EXPECT_FLOAT_EQ(Noise3(Vec3(1, 2, 3)) - Noise3(Vec3(1, 2, 3)), 0.f);
  float lo = 1, hi = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3 p(i * 0.173f, i * 0.071f, i * 0.029f);
    float v = Noise3(p);
    lo = std::min(lo, v), hi = std::max(hi, v);
    EXPECT_LT(std::abs(Noise3(p + Vec3(1e-3f, 0, 0)) - v), 0.01f);
  }
  EXPECT_GE(lo, 0.f);
  EXPECT_LE(hi, 1.f);
  EXPECT_LT(lo, 0.3f);
  EXPECT_GT(hi, 0.7f);
  EXPECT_FLOAT_EQ(F("noise(P * x)"), Noise3(Vec3(0.25f, 0.5f, 0.75f)));
  // Periodic noise repeats with its period.
  EXPECT_NEAR(F("pnoise(x + 4, 4)"), F("pnoise(x, 4)"), 1e-5);
  float c = F("cellnoise(x + 0.5)");
  EXPECT_FLOAT_EQ(c, F("cellnoise(x)"));  // constant within a cell
  EXPECT_GE(c, 0.f);
  EXPECT_LT(c, 1.f);
  Vec3 col = T("noise(P * x)", "", "color");
  EXPECT_FLOAT_EQ(col.x, Noise3(Vec3(0.25f, 0.5f, 0.75f)));
  float r = F("random()");
  EXPECT_GE(r, 0.f);
  EXPECT_LT(r, 1.f);
}

TEST(Builtins, Strings) {
  std::string err;
  auto p = CompileShader("s.sl", "surface t(output varying float r = 0) {"
                                 " string a = format(\"%s-%d-%.2f\", \"x\", 3, 0.5);"
                                 " if (a == \"x-3-0.50\") r += 1;"
                                 " if (concat(\"ab\", \"cd\") == \"abcd\") r += 10;"
                                 " if (match(\"^a.c$\", \"abc\") == 1) r += 100;"
                                 " if (match(\"^b\", \"abc\") == 0) r += 1000; }");
  ASSERT_TRUE(p) << p.message();
  Shader sh(std::make_shared<Program>(*p));
  ASSERT_TRUE(sh.Run().ok());
  EXPECT_EQ(sh.Value("r")[0], 1111);
  // All of that was folded: string built-ins with constant arguments are pure.
  EXPECT_TRUE(p->calls.empty());
}

TEST(Builtins, ArraysAndLength) {
  EXPECT_FLOAT_EQ(F("arraylength(a) + a[2]", "float a[5] = {0, 0, 7, 0, 0};"), 12.f);
}

}  // namespace
}  // namespace shl::sl
