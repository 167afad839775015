// Every implemented built-in against a reference value computed in C++.
#include <cmath>
#include <set>
#include <tuple>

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
  // PRMan's (and Aqsis') highlight exponent, 8 / roughness, which specular()
  // shares: L 60 degrees off N = V puts H 30 degrees off, so cos(30)^(8 / 0.25).
  EXPECT_NEAR(F("specularbrdf(vector(sqrt(3) / 2, 0, 0.5), normal(0, 0, 1), vector(0, 0, 1), x)"),
              std::pow(std::sqrt(3.f) / 2, 32.f), 1e-5);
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

// Runs `body` on a grid of n points with random() seeded by seed; returns
// the varying colour output c (3 floats per point).
std::vector<float> RandomGrid(const std::string& body, int n, uint64_t seed, const uint8_t* mask = nullptr) {
  auto p = CompileShader("r.sl", "surface t(output varying color c = 0) { " + body + " }");
  if (!p) {
    ADD_FAILURE() << p.message();
    return {};
  }
  Shader sh(std::make_shared<Program>(*p));
  sh.SetGrid(n);
  sh.SetRandomSeed(seed);
  Status st = sh.Run(mask);
  if (!st.ok()) {
    ADD_FAILURE() << st.message();
    return {};
  }
  const float* v = sh.Value("c");
  return std::vector<float>(v, v + size_t(n) * 3);
}

TEST(Builtins, RandomIsSeededByGridPointAndCall) {
  const int n = 10000;
  const std::string body = "c = color random();";
  std::vector<float> a = RandomGrid(body, n, 7);
  ASSERT_EQ(a.size(), size_t(n) * 3);
  // The same grid and seed give the same values (no generator state carried
  // over from earlier runs or other threads); another seed others.
  EXPECT_EQ(RandomGrid(body, n, 7), a);
  std::vector<float> b = RandomGrid(body, n, 8);
  int same = 0;
  for (size_t i = 0; i < a.size(); ++i) same += a[i] == b[i];
  EXPECT_LT(same, 20);
  // Uniform in [0,1): mean 1/2, variance 1/12 (standard errors 0.0017 and
  // 0.0005 over 30000 values), and no two points alike.
  double sum = 0, sq = 0;
  for (float v : a) {
    ASSERT_GE(v, 0.f);
    ASSERT_LT(v, 1.f);
    sum += v, sq += double(v) * v;
  }
  const double mean = sum / double(a.size()), var = sq / double(a.size()) - mean * mean;
  EXPECT_NEAR(mean, 0.5, 0.01);
  EXPECT_NEAR(var, 1.0 / 12, 0.003);
  std::set<std::tuple<float, float, float>> distinct;
  for (int i = 0; i < n; ++i) distinct.insert({a[size_t(i) * 3], a[size_t(i) * 3 + 1], a[size_t(i) * 3 + 2]});
  EXPECT_EQ(distinct.size(), size_t(n));
  // Neighbouring points are not correlated (lag-1 correlation near 0).
  double cov = 0;
  for (int i = 0; i + 1 < n; ++i) cov += (a[size_t(i) * 3] - 0.5) * (a[size_t(i + 1) * 3] - 0.5);
  EXPECT_NEAR(cov / (n - 1) * 12, 0, 0.05);
}

TEST(Builtins, RandomValuesOfAPointDependOnlyOnItsOwnCalls) {
  // Successive calls at one point differ; a point's values are the same
  // whether or not its neighbours run (a crop or a mask changes nothing).
  const std::string body = "float x = random(); float y = random(); c = color(x, y, x == y);";
  std::vector<float> all = RandomGrid(body, 8, 3);
  const uint8_t mask[8] = {0, 1, 0, 1, 1, 0, 0, 1};
  std::vector<float> some = RandomGrid(body, 8, 3, mask);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(all[size_t(i) * 3 + 2], 0.f) << i;
    if (mask[i]) {
      EXPECT_EQ(some[size_t(i) * 3], all[size_t(i) * 3]) << i;
    }
  }
  // In a loop each iteration draws anew.
  std::vector<float> loop = RandomGrid("float k; float last = -1, repeats = 0; for (k = 0; k < 50; k += 1) {"
                                       " float r = random(); repeats += r == last; last = r; } c = repeats;",
                                       4, 5);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(loop[size_t(i) * 3], 0.f) << i;
  // Stored to a uniform variable random() is one value for the grid, drawn
  // from a stream of its own (the varying values stay as they were).
  std::vector<float> uni = RandomGrid("uniform float u = random(); uniform float w; w = random();"
                                      " float x = random(); float y = random(); c = color(u, w, x);",
                                      8, 3);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(uni[size_t(i) * 3], uni[0]) << i;
    EXPECT_EQ(uni[size_t(i) * 3 + 1], uni[1]) << i;
    EXPECT_EQ(uni[size_t(i) * 3 + 2], all[size_t(i) * 3]) << i;
  }
  EXPECT_NE(uni[0], uni[1]);
  EXPECT_NE(uni[0], uni[2]);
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
