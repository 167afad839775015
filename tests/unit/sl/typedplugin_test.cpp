// Plugin calls typed at compile time by the plugin's own prototypes
// (tests/unit/sl/plugins/sltyped.cpp), string results, outputs to any lvalue
// and constants protected from plugins that write into their arguments.
#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"
#include "shadeops/api/rx.h"
#include "shadeops/host/shadeophost.h"

namespace shl::sl {
namespace {

CompileOutput CompileWithPlugins(const std::string& src, bool findPlugins = true) {
  CompileOptions opt;
  if (findPlugins) opt.pluginPath = {SHL_SL_PLUGIN_DIR};
  return CompileString("typed.sl", src, opt);
}

bool HasCall(const Program& p, const std::string& key) {
  for (const std::string& c : p.calls)
    if (c == key) return true;
  return false;
}

struct Ran {
  std::unique_ptr<Shader> sh;
  std::string error;
  float F(const char* name, int i) const {
    bool varying = false;
    const float* v = sh->Value(name, nullptr, &varying);
    return v ? v[varying ? i : 0] : -12345.f;
  }
};

Ran RunTyped(const Program& p, shadeop::PluginHost& host, int n = 4) {
  Ran r;
  r.sh = std::make_unique<Shader>(std::make_shared<Program>(p));
  r.sh->SetGrid(n);
  std::vector<float> s(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) s[size_t(i)] = float(i);
  (void)r.sh->SetGlobal("s", s.data());
  Status st = r.sh->SetPluginHost(&host);
  if (st.ok()) st = r.sh->Run();
  if (!st.ok()) r.error = st.message();
  return r;
}

TEST(TypedPlugins, ResultTypeComesFromThePrototype) {
  // tint() returns a colour: tint(s)[1] needs it without any context.
  auto out = CompileWithPlugins("plugin \"sltyped\";\n"
                                "surface t(output varying float g = 0) { g = tint(s)[1]; }");
  ASSERT_TRUE(out.ok()) << out.FirstError();
  ASSERT_EQ(out.shaders.size(), 1u);
  EXPECT_TRUE(HasCall(out.shaders[0], "plugin:tint(float)color"));
  for (const Diagnostic& d : out.diagnostics) EXPECT_NE(d.severity, Severity::Warning) << d.ToString();
  shadeop::PluginHost host({SHL_SL_PLUGIN_DIR});
  Ran r = RunTyped(out.shaders[0], host);
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.F("g", i), 2.f * i) << i;
}

TEST(TypedPlugins, WithoutThePluginTheContextDecidesWithAWarning) {
  auto out = CompileWithPlugins("plugin \"sltyped\";\nsurface t() { float x = tint(s)[1]; }", false);
  // tint() is taken to return a float, which cannot be indexed.
  EXPECT_FALSE(out.ok());
  bool warned = false;
  for (const Diagnostic& d : out.diagnostics)
    if (d.severity == Severity::Warning && d.message.find("cannot read plugin prototypes") != std::string::npos) {
      warned = true;
      EXPECT_EQ(d.where.line, 1);
    }
  EXPECT_TRUE(warned);
  auto ok = CompileWithPlugins("plugin \"sltyped\";\nsurface t() { color c = tint(s); }", false);
  EXPECT_TRUE(ok.ok()) << ok.FirstError();
}

TEST(TypedPlugins, UnknownFunctionOrBadArgumentsFailAtCompileTime) {
  auto out = CompileWithPlugins("plugin \"sltyped\";\nsurface t() { float x = nosuch(1); }");
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.FirstError().find("typed.sl:2:"), std::string::npos) << out.FirstError();
  EXPECT_NE(out.FirstError().find("nosuch"), std::string::npos) << out.FirstError();
  auto bad = CompileWithPlugins("plugin \"sltyped\";\nsurface t() { float a = 0, b = 0; split(1, a + 1, b); }");
  EXPECT_FALSE(bad.ok());  // an output argument must be an lvalue
}

TEST(TypedPlugins, OutputsReachAnyLvalue) {
  auto out = CompileWithPlugins("plugin \"sltyped\";\n"
                                "surface t(output varying float r = 0, g = 0, e = 0) {\n"
                                "  float a[3] = {0, 0, 0}; point p = 0;\n"
                                "  split(color(s, 2 * s, 0), a[1], p[2]);\n"
                                "  split(color(5, 6, 0), r, g);\n"
                                "  e = a[1] + 10 * zcomp(p); }");
  ASSERT_TRUE(out.ok()) << out.FirstError();
  shadeop::PluginHost host({SHL_SL_PLUGIN_DIR});
  Ran r = RunTyped(out.shaders[0], host);
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(r.F("e", i), i + 10.f * 2 * i) << i;
    EXPECT_EQ(r.F("r", i), 5) << i;
    EXPECT_EQ(r.F("g", i), 6) << i;
  }
}

TEST(TypedPlugins, StringResultsReachTheShader) {
  auto out = CompileWithPlugins("plugin \"sltyped\";\n"
                                "surface t(output float ok = 0) { string g = greet(\"world\");"
                                " ok = g == \"hello world\"; }");
  ASSERT_TRUE(out.ok()) << out.FirstError();
  shadeop::PluginHost host({SHL_SL_PLUGIN_DIR});
  Ran r = RunTyped(out.shaders[0], host);
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.F("ok", 0), 1);
}

TEST(TypedPlugins, ConstantsSurvivePluginsThatWriteTheirArguments) {
  // clobber()/clobberc() write 99/77 into their argument; the literal 1 is
  // one constant register shared by every use, so it must not change.
  auto out = CompileWithPlugins("plugin \"sltyped\";\n"
                                "surface t(output varying float a = 0, b = 0, c = 0, d = 0) {\n"
                                "  a = clobber(1); b = 1; c = clobberc(1); d = 1 + s; }");
  ASSERT_TRUE(out.ok()) << out.FirstError();
  shadeop::PluginHost host({SHL_SL_PLUGIN_DIR});
  Ran r = RunTyped(out.shaders[0], host);
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(r.F("a", i), 2) << i;
    EXPECT_EQ(r.F("b", i), 1) << i;
    EXPECT_EQ(r.F("c", i), 3) << i;
    EXPECT_EQ(r.F("d", i), 1 + i) << i;
  }
}

// Answers attribute "user:k" = 5 and a "shader" space scaled by 2.
class RxHost : public ShadingHost {
 public:
  bool SpaceToCurrent(const std::string& space, Matrix16& m) override {
    if (space != "shader") return ShadingHost::SpaceToCurrent(space, m);
    m = Matrix16{};
    m.m[0] = m.m[5] = m.m[10] = 2;
    return true;
  }
  bool Query(const std::string& function, const std::string& name, std::vector<float>& f,
             std::vector<std::string>& s) override {
    if (function == "attribute" && name == "user:k") return f = {5}, true;
    return ShadingHost::Query(function, name, f, s);
  }
};

TEST(TypedPlugins, RxServicesAnswerForTheCallingShader) {
  auto out = CompileWithPlugins("plugin \"sltyped\";\n"
                                "surface t(output varying float dn = 1, k = 0, none = 0, x = 0) {\n"
                                "  point p = point(s * 0.37, 0.5, 1.25);\n"
                                "  dn = rxnoise(p) - float noise(p); k = rxattr(\"user:k\"); none = rxattr(\"nosuch\");\n"
                                "  x = xcomp(rxshader(point(s, 0, 0))); }");
  ASSERT_TRUE(out.ok()) << out.FirstError();
  RxHost rx;
  shadeop::PluginHost host({SHL_SL_PLUGIN_DIR});
  Shader sh(std::make_shared<Program>(out.shaders[0]));
  sh.SetGrid(4);
  sh.SetHost(&rx);
  float s[4] = {0, 1, 2, 3};
  ASSERT_TRUE(sh.SetGlobal("s", s).ok());
  Status st = sh.SetPluginHost(&host);
  ASSERT_TRUE(st.ok()) << st.message();
  st = sh.Run();
  ASSERT_TRUE(st.ok()) << st.message();
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(sh.Value("dn")[i], 0) << i;  // the same noise as the language's
    EXPECT_EQ(sh.Value("x")[i], 2.f * i) << i;
  }
  EXPECT_EQ(sh.Value("k")[0], 5);
  EXPECT_EQ(sh.Value("none")[0], -1);
  // Outside a plugin call the shader-dependent services fail cleanly.
  RtMatrix m;
  EXPECT_NE(RxTransform(const_cast<char*>("shader"), const_cast<char*>("current"), 0, m), 0);
  float in[1] = {0.5f}, o[3];
  EXPECT_EQ(RxNoise(1, in, 3, o), 0);
  EXPECT_EQ(RxNoise(5, in, 1, o), 1);
}

}  // namespace
}  // namespace shl::sl
