#include <cmath>

#include <gtest/gtest.h>

#include "renderer/sl/builtins.h"
#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"
#include "tests/unit/sl/slrun.h"

namespace shl::sl {
namespace {

TEST(Vm, ArithmeticAndAssignmentOps) {
  auto r = Exec("surface t(output varying float x = 0, y = 0) {"
                " x = s * 2 + 1; x += 1; x *= 2; y = -x / 4; y -= 1; }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) {
    EXPECT_FLOAT_EQ(r.F("x", i), (i * 2 + 2) * 2.f);
    EXPECT_FLOAT_EQ(r.F("y", i), -(i * 2 + 2) * 2.f / 4 - 1);
  }
}

TEST(Vm, VaryingIfElseUnderMask) {
  auto r = Exec("surface t(output varying float x = 0) {"
                " if (s < 3) x = 1; else if (s < 6) x = 2; else x = 3; }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) EXPECT_EQ(r.F("x", i), i < 3 ? 1 : i < 6 ? 2 : 3) << i;
}

TEST(Vm, RunMaskLeavesInactivePointsAlone) {
  uint8_t mask[8] = {1, 0, 1, 0, 1, 0, 1, 0};
  auto prog = CompileShader("t.sl", "surface t() { Ci = s; }");
  ASSERT_TRUE(prog) << prog.message();
  Shader sh(std::make_shared<Program>(*prog));
  sh.SetGrid(8);
  std::vector<float> s{0, 1, 2, 3, 4, 5, 6, 7}, ci(24, 7.f);
  ASSERT_TRUE(sh.SetGlobal("s", s.data()).ok());
  ASSERT_TRUE(sh.SetGlobal("Ci", ci.data()).ok());
  ASSERT_TRUE(sh.Run(mask).ok());
  for (int i = 0; i < 8; ++i) EXPECT_EQ(sh.Value("Ci")[i * 3], i % 2 ? 7 : i) << i;
}

TEST(Vm, LoopWithVaryingBreakAndContinue) {
  // Sum k for k in 0..9, skipping odd k, stopping when k > s.
  auto r = Exec("surface t(output varying float x = 0) {"
                " float k; for (k = 0; k < 10; k += 1) { if (k > s) break;"
                " if (mod(k, 2) == 1) continue; x += k; } }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) {
    float want = 0;
    for (int k = 0; k < 10 && k <= i; ++k)
      if (k % 2 == 0) want += float(k);
    EXPECT_EQ(r.F("x", i), want) << i;
  }
}

TEST(Vm, WhileWithVaryingCondition) {
  auto r = Exec("surface t(output varying float x = 0) { float k = 0; while (k < s) { k += 1; x += 2; } }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) EXPECT_EQ(r.F("x", i), 2.f * i);
}

TEST(Vm, NestedLoopsBreakTwo) {
  auto r = Exec("surface t(output varying float x = 0) { float a, b;"
                " for (a = 0; a < 4; a += 1) for (b = 0; b < 4; b += 1) {"
                " if (a * 4 + b >= s) break 2; x += 1; } }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) EXPECT_EQ(r.F("x", i), float(std::min(i, 16)));
}

TEST(Vm, FunctionsWithVaryingReturnAndOutputs) {
  auto r = Exec("float f(float a) { if (a < 2) return 10; return a * 3; }"
                "void g(float a; output float b) { b = a + 100; }"
                "surface t(output varying float x = 0, y = 0) { x = f(s); g(s, y); }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) {
    EXPECT_EQ(r.F("x", i), i < 2 ? 10 : 3.f * i) << i;
    EXPECT_EQ(r.F("y", i), i + 100.f);
  }
}

TEST(Vm, ExternAndNestedFunctions) {
  auto r = Exec("float getS() { extern float s; return s * 2; }"
                "surface t(output varying float x = 0) { float base = 5;"
                " float h(float a) { extern float base; return a + base; }"
                " x = h(getS()); }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) EXPECT_EQ(r.F("x", i), 2.f * i + 5);
}

TEST(Vm, ArraysSizedAtRunTimeAndVaryingIndex) {
  auto r = Exec("surface t(uniform float Samples = 3; output varying float x = 0, y = 0) {"
                " float a[Samples * Samples]; uniform float k;"
                " for (k = 0; k < Samples * Samples; k += 1) a[k] = k * k;"
                " x = a[mod(s, 9)]; y = arraylength(a);"
                " float c[4] = {1, 2, 3, 4}; y += c[3]; }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) {
    EXPECT_EQ(r.F("x", i), float((i % 9) * (i % 9)));
    EXPECT_EQ(r.F("y", i), 13.f);
  }
}

TEST(Vm, ArrayIndexOutOfRangeIsARunTimeError) {
  auto r = Exec("surface t() { float a[3]; float i = s; a[i] = 1; }");
  EXPECT_NE(r.error.find("t.sl:1:"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("array index 3 out of range [0, 3)"), std::string::npos) << r.error;
}

TEST(Vm, TriplesComponentsAndCasts) {
  auto r = Exec("surface t(output varying float x = 0, y = 0) {"
                " point p = point(1, 2, s); vector v = vector(0, 0, 1);"
                " x = p . v + p[1]; p[0] = 5; y = xcomp(p) + length(p ^ v);"
                " color c = color \"hsv\" (0, 1, 1); Ci = c; }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) {
    EXPECT_FLOAT_EQ(r.F("x", i), i + 2.f);
    EXPECT_FLOAT_EQ(r.F("y", i), 5 + std::sqrt(25.f + 4.f));
    Vec3 c = r.C("Ci", i);
    EXPECT_FLOAT_EQ(c.x, 1);
    EXPECT_FLOAT_EQ(c.y, 0);
    EXPECT_FLOAT_EQ(c.z, 0);
  }
}

TEST(Vm, TernaryAndLogic) {
  auto r = Exec("surface t(output varying float x = 0) { x = (s > 2 && s < 5) || s == 7 ? 1 : -1; }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) EXPECT_EQ(r.F("x", i), ((i > 2 && i < 5) || i == 7) ? 1 : -1);
}

// A host with one distant light along +z and named spaces.
class TestHost : public ShadingHost {
 public:
  bool SpaceToCurrent(const std::string& space, Matrix16& m) override {
    m = Matrix16{};
    if (space == "current" || space == "camera") return true;
    if (space == "world") {  // world = camera translated by (10, 0, 0)
      m.m[12] = 10;
      return true;
    }
    if (space == "shader") {  // uniform scale by 2
      m.m[0] = m.m[5] = m.m[10] = 2;
      return true;
    }
    return false;
  }
  Status Illuminance(const IlluminanceQuery& q, std::vector<LightSample>& out) override {
    out.clear();
    LightSample l;
    l.L.assign(size_t(q.n) * 3, 0.f);
    l.Cl.assign(size_t(q.n) * 3, 0.5f);
    for (int i = 0; i < q.n; ++i) l.L[size_t(i) * 3 + 2] = 1;
    out.push_back(l);
    LightSample amb;
    amb.Cl.assign(size_t(q.n) * 3, 0.25f);
    out.push_back(amb);
    return {};
  }
};

TEST(Vm, TransformsWithNamedSpaces) {
  TestHost host;
  auto r = Exec("surface t(output varying float x = 0, y = 0, z = 0, w = 0) {"
                " point p = transform(\"world\", point(1, 2, 3));"
                " point q = point \"shader\" (1, 1, 1);"
                " vector v = vtransform(\"world\", vector(1, 0, 0));"
                " normal n = ntransform(\"shader\", \"current\", normal(0, 0, 1));"
                " x = xcomp(p); y = xcomp(q); z = xcomp(v); w = zcomp(n); }",
                2, &host);
  ASSERT_EQ(r.error, "");
  EXPECT_FLOAT_EQ(r.F("x", 0), 1 - 10);  // current -> world subtracts the translation
  EXPECT_FLOAT_EQ(r.F("y", 0), 2);
  EXPECT_FLOAT_EQ(r.F("z", 0), 1);
  EXPECT_FLOAT_EQ(r.F("w", 0), 0.5f);  // normals use the inverse transpose
}

TEST(Vm, UnknownSpaceIsAnError) {
  auto r = Exec("surface t() { point p = transform(\"nowhere\", P); }");
  EXPECT_NE(r.error.find("unknown coordinate system 'nowhere'"), std::string::npos) << r.error;
}

TEST(Vm, IlluminanceLoopAndDiffuse) {
  TestHost host;
  auto r = Exec("surface t(output varying float x = 0) {"
                " normal Nn = normal(0, 0, 1); color c = 0;"
                " illuminance(P, Nn, PI / 2) { c += Cl * (normalize(L) . Nn); x += 1; }"
                " Ci = c + diffuse(Nn) + ambient(); }",
                4, &host);
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(r.F("x", i), 1);  // the ambient light is not part of illuminance
    EXPECT_FLOAT_EQ(r.C("Ci", i).x, 0.5f + 0.5f + 0.25f);
  }
}

TEST(Vm, LightShaderIlluminatePair) {
  auto light = CompileShader("l.sl",
                             "light spot(float intensity = 2) {"
                             " illuminate(point(0, 0, 10), vector(0, 0, -1), radians(30)) { Cl = intensity; } }");
  ASSERT_TRUE(light) << light.message();
  Shader ls(std::make_shared<Program>(*light));
  class Host : public ShadingHost {
   public:
    LightList lights;
    Status Illuminance(const IlluminanceQuery& q, std::vector<LightSample>& out) override {
      return lights.Illuminate(q, out);
    }
  } host;
  host.lights.Add(&ls);
  auto prog = CompileShader("s.sl", "surface m() { normal Nn = normalize(N); Ci = diffuse(Nn); }");
  ASSERT_TRUE(prog) << prog.message();
  Shader sh(std::make_shared<Program>(*prog));
  sh.SetGrid(2);
  sh.SetHost(&host);
  // Point 0 is under the light; point 1 is outside its 30-degree cone.
  float P[6] = {0, 0, 0, 20, 0, 0}, N[6] = {0, 0, 1, 0, 0, 1};
  ASSERT_TRUE(sh.SetGlobal("P", P).ok());
  ASSERT_TRUE(sh.SetGlobal("N", N).ok());
  ASSERT_TRUE(sh.Run().ok());
  const float* ci = sh.Value("Ci");
  EXPECT_FLOAT_EQ(ci[0], 2.f);
  EXPECT_FLOAT_EQ(ci[3], 0.f);
}

// ambient() runs the ambient lights alone: a light with illuminate() gives
// ambient() nothing, and its run (a shadow lookup, rays) is its cost.
TEST(Vm, AmbientRunsOnlyAmbientLights) {
  auto spot = CompileShader("l.sl", "light spot() { illuminate(point(0, 0, 10)) { Cl = 2; } }");
  auto amb = CompileShader("a.sl", "light amb() { Cl = 0.25; }");
  ASSERT_TRUE(spot) << spot.message();
  ASSERT_TRUE(amb) << amb.message();
  Shader spotShader(std::make_shared<Program>(*spot)), ambShader(std::make_shared<Program>(*amb));
  class Host : public ShadingHost {
   public:
    LightList lights;
    int samples = 0, ambientQueries = 0;
    Status Illuminance(const IlluminanceQuery& q, std::vector<LightSample>& out) override {
      Status s = lights.Illuminate(q, out);
      samples += int(out.size());
      ambientQueries += q.ambientOnly;
      return s;
    }
  } host;
  host.lights.Add(&spotShader);
  host.lights.Add(&ambShader);
  auto prog = CompileShader("s.sl", "surface m() { normal Nn = normalize(N); Ci = ambient() + diffuse(Nn); }");
  ASSERT_TRUE(prog) << prog.message();
  Shader sh(std::make_shared<Program>(*prog));
  sh.SetGrid(1);
  sh.SetHost(&host);
  float P[3] = {0, 0, 0}, N[3] = {0, 0, 1};
  ASSERT_TRUE(sh.SetGlobal("P", P).ok());
  ASSERT_TRUE(sh.SetGlobal("N", N).ok());
  ASSERT_TRUE(sh.Run().ok());
  EXPECT_FLOAT_EQ(sh.Value("Ci")[0], 2.25f);
  EXPECT_EQ(host.ambientQueries, 1);
  EXPECT_EQ(host.samples, 3);  // ambient(): the ambient light; diffuse(): both
}

TEST(Vm, DerivativesOverTheGrid) {
  auto prog = CompileShader("t.sl", "surface t(output varying float x = 0, y = 0) { x = Du(u * u); y = Dv(3 * v); }");
  ASSERT_TRUE(prog) << prog.message();
  Shader sh(std::make_shared<Program>(*prog));
  const int nu = 4, nv = 3;
  sh.SetGrid(nu * nv, nu, nv);
  std::vector<float> u, v, du(nu * nv, 0.25f), dv(nu * nv, 0.5f);
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) u.push_back(i * 0.25f), v.push_back(j * 0.5f);
  ASSERT_TRUE(sh.SetGlobal("u", u.data()).ok());
  ASSERT_TRUE(sh.SetGlobal("v", v.data()).ok());
  ASSERT_TRUE(sh.SetGlobal("du", du.data()).ok());
  ASSERT_TRUE(sh.SetGlobal("dv", dv.data()).ok());
  ASSERT_TRUE(sh.Run().ok());
  const float* x = sh.Value("x");
  const float* y = sh.Value("y");
  // Forward difference of u^2: ((u+du)^2 - u^2)/du = 2u + du.
  EXPECT_FLOAT_EQ(x[0], 0.25f);
  EXPECT_FLOAT_EQ(x[1], 2 * 0.25f + 0.25f);
  EXPECT_FLOAT_EQ(x[3], 2 * 0.5f + 0.25f);  // last column: backward difference
  EXPECT_FLOAT_EQ(y[5], 3.f);
}

TEST(Vm, ParametersBoundByTheHost) {
  auto prog = CompileShader("t.sl", "surface t(float Kd = 0.5; color tint = color(1, 0, 0); string name = \"a\";"
                                    " output varying float x = 0) { x = Kd * comp(tint, 1); if (name == \"b\") x += 100; }");
  ASSERT_TRUE(prog) << prog.message();
  Shader sh(std::make_shared<Program>(*prog));
  sh.SetGrid(2);
  float kd = 4, tint[3] = {0, 2, 0};
  ASSERT_TRUE(sh.SetParameter("Kd", &kd, 1).ok());
  ASSERT_TRUE(sh.SetParameter("tint", tint, 1).ok());
  ASSERT_TRUE(sh.SetParameter("name", std::string("b")).ok());
  EXPECT_FALSE(sh.SetParameter("nope", &kd, 1).ok());
  ASSERT_TRUE(sh.Run().ok());
  EXPECT_FLOAT_EQ(sh.Value("x")[0], 108);
  sh.ResetParameters();
  ASSERT_TRUE(sh.Run().ok());
  EXPECT_FLOAT_EQ(sh.Value("x")[0], 0);
}

TEST(Vm, PluginCallWithoutHostFailsAtRunTime) {
  auto r = Exec("plugin \"shadeop_sh\"; surface t() { float y = shadeop_SH(1, 0, 0.5, 0.5); }");
  EXPECT_NE(r.error.find("no plugin host"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("shadeop_SH"), std::string::npos) << r.error;
}

TEST(Vm, ServicesReportNotAvailable) {
  auto r = Exec("surface t() { float o = occlusion(P, N, 16); }");
  EXPECT_NE(r.error.find("occlusion: not available"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace shl::sl
