// Shading-language forms that shaders written for other renderers use:
// spline() for every basis and type, noise/cellnoise of 1-4 arguments,
// option()/attribute() into arrays, the light globals Ps and Ns,
// random() in a uniform context, component-wise colour math.
#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"
#include "tests/unit/sl/slrun.h"

namespace shl::sl {
namespace {

using Result = ::shl::sl::Run;  // (Run alone names testing::Test::Run inside TEST)

// Runs `body` in a surface with output floats a..h on 8 points (s = 0..7).
Result Outputs(const std::string& body, ShadingHost* host = nullptr) {
  return Exec("surface t(output varying float a = 0, b = 0, c = 0, d = 0, e = 0, f = 0, g = 0, h = 0) {" + body + "}",
              8, host);
}

TEST(SlCompat, CatmullRomSplineInterpolatesItsKnotsAndReproducesQuadratics) {
  // Values k^2 at knots k = 0..4: the curve runs from knot 1 (t = 0) to knot 3 (t = 1) and is x^2 there.
  Result r = Outputs("float x = s / 7; a = spline(x, 0, 1, 4, 9, 16); b = spline(\"catmull-rom\", x, 0, 1, 4, 9, 16);"
                  "float arr[5] = {0, 1, 4, 9, 16}; c = spline(x, arr); d = spline(\"catmull-rom\", x, arr);");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < 8; ++i) {
    const float x = 1 + 2 * float(i) / 7;
    for (const char* v : {"a", "b", "c", "d"}) EXPECT_NEAR(r.F(v, i), x * x, 1e-4) << v << " " << i;
  }
  Result k = Outputs("a = spline(0, 5, 7, 11, 13); b = spline(1, 5, 7, 11, 13); c = spline(0.5, 0, 1, 4, 9, 16);");
  ASSERT_EQ(k.error, "");
  EXPECT_FLOAT_EQ(k.F("a", 0), 7);
  EXPECT_FLOAT_EQ(k.F("b", 0), 11);
  EXPECT_FLOAT_EQ(k.F("c", 0), 4);  // the middle knot
}

TEST(SlCompat, EveryBasisMeetsItsClosedForm) {
  Result r = Outputs(
      "float x = s / 7;"
      "a = spline(\"bezier\", x, 0, 1, 2, 3);"           // a straight control polygon: 3x
      "b = spline(\"bezier\", x, 0, 0, 1, 1, 1, 2, 2);"  // two segments, knot 3 at x = 0.5
      "c = spline(\"bspline\", x, 0, 1, 2, 3, 4, 5);"    // linear data: 1 + 3x
      "d = spline(\"b-spline\", x, 0, 1, 2, 3, 4, 5);"
      "e = spline(\"hermite\", x, 0, 0, 1, 0);"          // p0 d0 p1 d1: 3x^2 - 2x^3
      "f = spline(\"hermite\", x, 0, 1, 1, 1);"          // unit slopes: x
      "g = spline(\"linear\", x, 9, 0, 10, 20, 9);"      // 0 -> 10 -> 20, first and last unused
      "h = spline(\"power\", x, 1, 2, 3, 4);");          // x^3 + 2x^2 + 3x + 4
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < 8; ++i) {
    const double x = double(i) / 7;
    EXPECT_NEAR(r.F("a", i), 3 * x, 1e-5) << i;
    EXPECT_NEAR(r.F("c", i), 1 + 3 * x, 1e-5) << i;
    EXPECT_NEAR(r.F("d", i), 1 + 3 * x, 1e-5) << i;
    EXPECT_NEAR(r.F("e", i), 3 * x * x - 2 * x * x * x, 1e-5) << i;
    EXPECT_NEAR(r.F("f", i), x, 1e-5) << i;
    EXPECT_NEAR(r.F("g", i), 20 * x, 1e-4) << i;
    EXPECT_NEAR(r.F("h", i), x * x * x + 2 * x * x + 3 * x + 4, 1e-4) << i;
  }
  Result k = Outputs("a = spline(\"bezier\", 0.5, 0, 0, 1, 1, 1, 2, 2); b = spline(\"bezier\", 1, 0, 0, 1, 1, 1, 2, 2);");
  EXPECT_FLOAT_EQ(k.F("a", 0), 1);  // the shared control value between the segments
  EXPECT_FLOAT_EQ(k.F("b", 0), 2);
}

TEST(SlCompat, SplinesOfColoursPointsAndVectorsAndTheirArrays) {
  Result r = Outputs(
      "float x = s / 7;"
      "color cc = spline(x, color(0), color(0), color(1, 2, 3), color(1, 2, 3));"
      "point pp = spline(\"linear\", x, point(0), point(0), point(2, 4, 6), point(0));"
      "vector va[4] = {vector(0), vector(0), vector(0, 0, 8), vector(0, 0, 8)};"
      "vector vv = spline(\"catmull-rom\", x, va);"
      "a = comp(cc, 0); b = comp(cc, 2); c = ycomp(pp); d = zcomp(vv);");
  ASSERT_EQ(r.error, "");
  EXPECT_FLOAT_EQ(r.F("a", 0), 0);
  EXPECT_FLOAT_EQ(r.F("b", 7), 3);
  EXPECT_NEAR(r.F("c", 3), 4 * 3.0 / 7, 1e-5);
  EXPECT_NEAR(r.F("d", 7), 8, 1e-5);
  // Symmetric data: halfway is half the step.
  Result h = Outputs("color cc = spline(0.5, color(0), color(0), color(1, 2, 3), color(1, 2, 3)); a = comp(cc, 1);");
  EXPECT_NEAR(h.F("a", 0), 1, 1e-6);
}

TEST(SlCompat, SplineErrorsNameTheBasisAndTheCount) {
  Result r = Outputs("float x = s / 7; a = spline(\"bezier\", x, 0, 1, 2, 3, 4);");
  EXPECT_NE(r.error.find("bezier basis needs 4 + 3k values, not 5"), std::string::npos) << r.error;
  Result u = Outputs("float x = s / 7; a = spline(\"cubic\", x, 0, 1, 2, 3);");
  EXPECT_NE(u.error.find("unknown basis \"cubic\""), std::string::npos) << u.error;
}

TEST(SlCompat, CellnoiseOfOneToFourArgumentsIsConstantInsideEachCell) {
  Result r = Outputs(
      "a = cellnoise(1.2, 3.7) - cellnoise(1.9, 3.1);"
      "b = cellnoise(point(1.2, 2.5, 3.5), 4.2) - cellnoise(point(1.8, 2.1, 3.9), 4.7);"
      "color c1 = cellnoise(s + 0.5), c2 = cellnoise(s + 0.25);"
      "c = comp(c1, 1) - comp(c2, 1);"
      "d = cellnoise(s, 0.5); e = cellnoise(s + 0.5, 0.25);"
      "point p1 = cellnoise(point(s, 0, 0), 2.5); f = ycomp(p1);"
      "vector v1 = cellnoise(point(s, 1, 2)); g = xcomp(v1);"
      "h = cellnoise(point(s, 0, 0), 1.5) - cellnoise(point(s, 0, 0), 2.5);");
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.F("a", 0), 0);
  EXPECT_EQ(r.F("b", 0), 0);
  int differentCells = 0, differentW = 0;
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(r.F("c", i), 0) << i;
    EXPECT_EQ(r.F("d", i), r.F("e", i)) << i;  // same cell (i, 0)
    for (const char* v : {"d", "f", "g"}) {
      EXPECT_GE(r.F(v, i), 0);
      EXPECT_LT(r.F(v, i), 1);
    }
    if (i > 0 && r.F("d", i) != r.F("d", i - 1)) ++differentCells;
    if (r.F("h", i) != 0) ++differentW;
  }
  EXPECT_GE(differentCells, 6);  // neighbouring cells differ
  EXPECT_GE(differentW, 7);      // the fourth coordinate is a cell too
}

TEST(SlCompat, NoiseOfOneToFourArgumentsInEveryResultType) {
  Result r = Outputs(
      "float x = s / 7;"
      "color c1 = noise(x, 0.3), c2 = noise(point(x, 1, 2), 0.4);"
      "point p1 = noise(x), p2 = noise(x, 0.3), p3 = noise(point(x, 1, 2), 0.4);"
      "vector v1 = noise(x, 0.3);"
      "a = comp(c1, 0); b = comp(c2, 2); c = xcomp(p1); d = xcomp(p2); e = zcomp(p3); f = xcomp(v1);"
      "g = noise(x, 0.3); h = abs(noise(x + 0.001, 0.3) - noise(x, 0.3));");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < 8; ++i) {
    for (const char* v : {"a", "b", "c", "d", "e", "f"}) {
      EXPECT_GE(r.F(v, i), 0) << v;
      EXPECT_LE(r.F(v, i), 1) << v;
    }
    EXPECT_EQ(r.F("a", i), r.F("g", i));  // a colour's first component is the float form
    EXPECT_EQ(r.F("d", i), r.F("g", i));
    EXPECT_LT(r.F("h", i), 0.01);  // continuous
  }
}

class QueryHost : public ShadingHost {
 public:
  bool Query(const std::string& function, const std::string& name, std::vector<float>& f,
             std::vector<std::string>& s) override {
    if (function == "option" && name == "Format") return f = {640, 480, 1}, true;
    if (function == "attribute" && name == "user:corners") return f = {1, 2, 3, 4, 5, 6}, true;
    return ShadingHost::Query(function, name, f, s);
  }
};

TEST(SlCompat, OptionAndAttributeWriteIntoArrays) {
  QueryHost host;
  Result r = Outputs(
      "uniform float fmt[3] = {0, 0, 0}; float small[2] = {7, 7}; point corners[2] = {point(0), point(0)};"
      "a = option(\"Format\", fmt); b = fmt[0]; c = fmt[1] * fmt[2];"
      "d = option(\"Format\", small) + small[0] + small[1];"
      "e = attribute(\"user:corners\", corners); f = zcomp(corners[1]) + xcomp(corners[0]);",
      &host);
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.F("a", 0), 1);
  EXPECT_EQ(r.F("b", 0), 640);
  EXPECT_EQ(r.F("c", 0), 480);
  EXPECT_EQ(r.F("d", 0), 14);  // 3 values do not fit 2: not found, untouched
  EXPECT_EQ(r.F("e", 0), 1);
  EXPECT_EQ(r.F("f", 3), 7);
}

class LightHost : public ShadingHost {
 public:
  LightList lights;
  Status Illuminance(const IlluminanceQuery& q, std::vector<LightSample>& out) override {
    return lights.Illuminate(q, out);
  }
};

TEST(SlCompat, LightShadersSeeThePointAndNormalBeingLitAsPsAndNs) {
  for (const char* src : {"light l() { Cl = color(xcomp(Ns), ycomp(Ns), zcomp(Ns) + xcomp(Ps)); }",
                          "light l() { illuminate(point(0, 0, 10)) { Cl = color(xcomp(Ns), ycomp(Ns), zcomp(Ns) + xcomp(Ps)); } }"}) {
    auto lp = CompileShader("l.sl", src);
    ASSERT_TRUE(lp) << lp.message();
    Shader light(std::make_shared<Program>(*lp));
    LightHost host;
    host.lights.Add(&light);
    auto sp = CompileShader("s.sl", "surface s() { color c = 0; illuminance(P) { c += Cl; } Ci = c + ambient(); }");
    ASSERT_TRUE(sp) << sp.message();
    Shader surf(std::make_shared<Program>(*sp));
    const int n = 3;
    surf.SetGrid(n);
    surf.SetHost(&host);
    float P[n * 3] = {10, 0, 0, 20, 0, 0, 30, 0, 0}, N[n * 3] = {0, 0, 1, 0, 1, 0, 1, 0, 0};
    ASSERT_TRUE(surf.SetGlobal("P", P).ok());
    ASSERT_TRUE(surf.SetGlobal("N", N).ok());
    ASSERT_TRUE(surf.Run().ok());
    const float* ci = surf.Value("Ci");
    for (int i = 0; i < n; ++i) {
      EXPECT_FLOAT_EQ(ci[i * 3], N[i * 3]) << src << i;
      EXPECT_FLOAT_EQ(ci[i * 3 + 1], N[i * 3 + 1]) << src << i;
      EXPECT_FLOAT_EQ(ci[i * 3 + 2], N[i * 3 + 2] + P[i * 3]) << src << i;
    }
  }
}

TEST(SlCompat, RandomInAUniformContextIsOneValuePerGrid) {
  Result r = Outputs("uniform float u = random(); uniform float w; w = random(); uniform color uc = random();"
                  "a = u; b = w; c = comp(uc, 1); d = random();");
  ASSERT_EQ(r.error, "");
  for (int i = 1; i < 8; ++i) {
    EXPECT_EQ(r.F("a", i), r.F("a", 0));
    EXPECT_EQ(r.F("b", i), r.F("b", 0));
    EXPECT_EQ(r.F("c", i), r.F("c", 0));
  }
  EXPECT_NE(r.F("a", 0), r.F("b", 0));
  EXPECT_NE(r.F("d", 1), r.F("d", 0));  // varying: a value per point
}

TEST(SlCompat, ComponentWiseColourMath) {
  Result r = Outputs(
      "color x = pow(color(4, 9, 16), 0.5), y = pow(color(2, 3, 4), color(2, 1, 0.5));"
      "color z = clamp(color(-1, 0.5, 2), 0, 1), m = mod(color(5, 7, 9), 4), fl = floor(color(1.5, -0.5, 2));"
      "color sq = sqrt(color(1, 4, 9)), ab = abs(color(-1, 2, -3)), mx = max(color(1, 5, 3), 2);"
      "a = comp(x, 0) + comp(x, 1) * 10 + comp(x, 2) * 100;"
      "b = comp(y, 0) + comp(y, 1) * 10 + comp(y, 2) * 100;"
      "c = comp(z, 0) + comp(z, 1) * 10 + comp(z, 2) * 100;"
      "d = comp(m, 0) + comp(m, 1) * 10 + comp(m, 2) * 100;"
      "e = comp(fl, 0) + comp(fl, 1) * 10 + comp(fl, 2) * 100;"
      "f = comp(sq, 0) + comp(sq, 1) * 10 + comp(sq, 2) * 100;"
      "g = comp(ab, 0) + comp(ab, 1) * 10 + comp(ab, 2) * 100;"
      "h = comp(mx, 0) + comp(mx, 1) * 10 + comp(mx, 2) * 100;");
  ASSERT_EQ(r.error, "");
  EXPECT_FLOAT_EQ(r.F("a", 0), 2 + 30 + 400);
  EXPECT_FLOAT_EQ(r.F("b", 0), 4 + 30 + 200);
  EXPECT_FLOAT_EQ(r.F("c", 0), 0 + 5 + 100);
  EXPECT_FLOAT_EQ(r.F("d", 0), 1 + 30 + 100);
  EXPECT_FLOAT_EQ(r.F("e", 0), 1 - 10 + 200);
  EXPECT_FLOAT_EQ(r.F("f", 0), 1 + 20 + 300);
  EXPECT_FLOAT_EQ(r.F("g", 0), 1 + 20 + 300);
  EXPECT_FLOAT_EQ(r.F("h", 0), 2 + 50 + 300);
}

}  // namespace
}  // namespace shl::sl
