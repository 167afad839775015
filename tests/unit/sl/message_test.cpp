// Message passing between shaders (lightsource(), surface()) and renderer
// queries (attribute(), option(), rendererinfo()).
#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"
#include "tests/unit/sl/slrun.h"

namespace shl::sl {
namespace {

std::shared_ptr<Program> Compile(const std::string& src) {
  auto p = CompileShader("m.sl", src);
  EXPECT_TRUE(p) << p.message();
  return p ? std::make_shared<Program>(*p) : nullptr;
}

class LightHost : public ShadingHost {
 public:
  LightList lights;
  Status Illuminance(const IlluminanceQuery& q, std::vector<LightSample>& out) override {
    return lights.Illuminate(q, out);
  }
};

// Two lights above the points (i, 0, 0): their output parameters carry a
// per-point value (x of the lit point times a per-light factor) and a colour.
struct Scene {
  std::unique_ptr<Shader> l1, l2, surf;
  LightHost host;
  static constexpr int n = 4;
  void Setup(const std::string& surfaceSrc) {
    const char* light =
        "light k(float factor = 1; output varying float spot = 0; output color tint = 0;"
        "        output uniform float __nonspecular = 0; string __category = \"key\") {"
        " illuminate(point(0, 0, 10)) { Cl = 1; spot = xcomp(Ps) * factor; tint = color(factor, 0, 1); } }";
    l1 = std::make_unique<Shader>(Compile(light));
    l2 = std::make_unique<Shader>(Compile(light));
    float f2 = 10, ns = 1;
    ASSERT_TRUE(l2->SetParameter("factor", &f2, 1).ok());
    ASSERT_TRUE(l2->SetParameter("__nonspecular", &ns, 1).ok());
    ASSERT_TRUE(l2->SetParameter("__category", std::string("fill")).ok());
    host.lights.Add(l1.get());
    host.lights.Add(l2.get());
    surf = std::make_unique<Shader>(Compile(surfaceSrc));
    surf->SetGrid(n);
    surf->SetHost(&host);
    float P[n * 3] = {};
    for (int i = 0; i < n; ++i) P[i * 3] = float(i);
    ASSERT_TRUE(surf->SetGlobal("P", P).ok());
  }
  float F(const char* name, int i) const {
    bool varying = false;
    const float* v = surf->Value(name, nullptr, &varying);
    return v[varying ? i : 0];
  }
};

TEST(Message, LightsourceReadsTheCurrentLightsOutputs) {
  Scene sc;
  sc.Setup("surface s(output varying float sum = 0, found = 0, nonspec = 0, missing = 7, tintr = 0) {"
           " float v = 0, ns = 0, m = 7; color c = 0;"
           " illuminance(P) {"
           "   found += lightsource(\"spot\", v); sum += v;"
           "   if (lightsource(\"__nonspecular\", ns) != 0) nonspec += ns;"
           "   missing = lightsource(\"nosuch\", m) + m;"
           "   found += lightsource(\"tint\", c); tintr += comp(c, 0);"
           " } }");
  ASSERT_TRUE(sc.surf->Run().ok());
  for (int i = 0; i < Scene::n; ++i) {
    EXPECT_EQ(sc.F("found", i), 4) << i;
    EXPECT_FLOAT_EQ(sc.F("sum", i), i * 1.f + i * 10.f) << i;  // both lights, per point
    EXPECT_EQ(sc.F("nonspec", i), 1) << i;                     // only the second light
    EXPECT_EQ(sc.F("missing", i), 7) << i;                     // left alone, 0 returned
    EXPECT_EQ(sc.F("tintr", i), 11) << i;
  }
}

TEST(Message, LightsourceTypeMismatchAndOutsideIlluminance) {
  Scene sc;
  sc.Setup("surface s(output varying float a = 0, b = 0) {"
           " point p = 0; float f = 3;"
           " a = lightsource(\"spot\", f) + f;"              // outside illuminance: 0, f unchanged
           " illuminance(P) { b += lightsource(\"tint\", p); } }");  // colour into a point: no
  ASSERT_TRUE(sc.surf->Run().ok());
  EXPECT_EQ(sc.F("a", 0), 3);
  EXPECT_EQ(sc.F("b", 0), 0);
}

TEST(Message, IlluminanceCategoryFromLightParameter) {
  Scene sc;
  sc.Setup("surface s(output varying float k = 0, f = 0) {"
           " illuminance(\"key\", P) { k += 1; } illuminance(\"-key\", P) { f += 1; } }");
  ASSERT_TRUE(sc.surf->Run().ok());
  EXPECT_EQ(sc.F("k", 0), 1);
  EXPECT_EQ(sc.F("f", 0), 1);
}

TEST(Message, LightReadsSurfaceParameters) {
  // The light scales its colour by the surface's Kd (uniform) and per-point mask (varying).
  auto light = std::make_unique<Shader>(Compile(
      "light k() { float kd = -1, w = -1; string nm = \"\"; float named = surface(\"label\", nm);"
      " illuminate(point(0, 0, 10)) {"
      "   float got = surface(\"Kd\", kd) + surface(\"weight\", w) + named + surface(\"nosuch\", kd);"
      "   Cl = color(kd * w, got, nm == \"shiny\" ? 1 : 0); } }"));
  LightHost host;
  host.lights.Add(light.get());
  Shader surf(Compile("surface s(float Kd = 0.25; varying float weight = 0; string label = \"shiny\") {"
                      " color c = 0; illuminance(P) { c += Cl; } Ci = c; }"));
  const int n = 3;
  surf.SetGrid(n);
  surf.SetHost(&host);
  float weight[n] = {1, 2, 3}, P[n * 3] = {};
  ASSERT_TRUE(surf.SetParameter("weight", weight, n).ok());
  ASSERT_TRUE(surf.SetGlobal("P", P).ok());
  ASSERT_TRUE(surf.Run().ok());
  const float* ci = surf.Value("Ci");
  for (int i = 0; i < n; ++i) {
    EXPECT_FLOAT_EQ(ci[i * 3], 0.25f * weight[i]) << i;
    EXPECT_EQ(ci[i * 3 + 1], 3) << i;
    EXPECT_EQ(ci[i * 3 + 2], 1) << i;
  }
}

TEST(Message, DisplacementReadsItsSurfaceThroughSetMessageShader) {
  Shader surf(Compile("surface s(float bumpscale = 0.5) { Ci = 0; }"));
  Shader disp(Compile("displacement d(output varying float h = 0) { float b = 0; if (surface(\"bumpscale\", b) != 0) h = b * 4; }"));
  disp.SetGrid(2);
  surf.SetGrid(2);
  ASSERT_TRUE(disp.Run().ok());
  EXPECT_EQ(disp.Value("h")[0], 0);  // no surface set: not found
  disp.SetMessageShader("surface", &surf);
  ASSERT_TRUE(disp.Run().ok());
  EXPECT_EQ(disp.Value("h")[1], 2);
  ParamValue v;
  ASSERT_TRUE(surf.Parameter("bumpscale", v));
  EXPECT_EQ(v.type, BaseType::Float);
  EXPECT_FALSE(v.varying);
  EXPECT_EQ(v.f, std::vector<float>{0.5f});
  EXPECT_FALSE(surf.Parameter("nosuch", v));
}

class QueryHost : public ShadingHost {
 public:
  bool Query(const std::string& function, const std::string& name, std::vector<float>& f,
             std::vector<std::string>& s) override {
    if (function == "attribute" && name == "identifier:name") return s = {"bunny"}, true;
    if (function == "attribute" && name == "user:scale") return f = {3}, true;
    if (function == "option" && name == "Format") return f = {640, 480, 1}, true;
    return ShadingHost::Query(function, name, f, s);
  }
};

TEST(Message, AttributeOptionRendererInfoThroughTheHost) {
  QueryHost host;
  auto r = Exec("surface s(output float sc = 0, w = 0, ok = 0, bad = 5, both = 0) {"
                " string nm = \"\", rn = \"\"; point fmt = 0; float ver[4] = {0, 0, 0, 0}; float x = 5;"
                " ok = attribute(\"identifier:name\", nm) + attribute(\"user:scale\", sc)"
                "    + option(\"Format\", fmt) + rendererinfo(\"renderer\", rn);"
                " w = xcomp(fmt); both = nm == \"bunny\" && rn == \"shlight\";"
                " bad = attribute(\"user:scale\", fmt) + option(\"nosuch\", x) + x; }",
                2, &host);
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.F("ok", 0), 4);
  EXPECT_EQ(r.F("sc", 0), 3);
  EXPECT_EQ(r.F("w", 0), 640);
  EXPECT_EQ(r.F("both", 0), 1);
  EXPECT_EQ(r.F("bad", 0), 5);  // wrong size and unknown name: 0, variables untouched
}

}  // namespace
}  // namespace shl::sl

namespace shl::sl {
namespace {
TEST(Message, PrintfAndFormatTakeStringsAnywhere) {
  // Regression: the validator took printf's values for ("name", value) pairs.
  auto p = CompileShader("p.sl", "surface s() { string a = \"x\", b = \"y\"; printf(\"%s %s %f\\n\", a, b, 1);"
                                  " string c = format(\"%s%s\", a, b); }");
  EXPECT_TRUE(p) << p.message();
}
}  // namespace
}  // namespace shl::sl
