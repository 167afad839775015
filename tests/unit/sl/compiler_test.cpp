#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"

namespace shl::sl {
namespace {

std::string FirstError(const std::string& src) {
  CompileOutput out = CompileString("e.sl", src);
  return out.FirstError();
}

TEST(Checker, ErrorsNameFileLineAndColumn) {
  EXPECT_EQ(FirstError("surface s() {\n  float a = b;\n}"), "e.sl:2:13: error: unknown variable 'b'");
  EXPECT_EQ(FirstError("surface s() { string a = \"x\"; float f = a + 1; }"),
            "e.sl:1:43: error: operator '+' cannot combine string and float");
  EXPECT_EQ(FirstError("surface s() { color c = 1; vector v = 0; c = c + v; }"),
            "e.sl:1:48: error: cannot combine color and vector with '+'");
  EXPECT_EQ(FirstError("surface s() { break; }"), "e.sl:1:15: error: break outside a loop");
  EXPECT_EQ(FirstError("surface s() { float a[3]; a[3] = 1; }"),
            "e.sl:1:29: error: array index 3 out of range [0, 3)");
  // Huge and infinite constant indices, on loads and on stores.
  EXPECT_EQ(FirstError("surface s() { float a[3]; float x = a[1e39]; }"),
            "e.sl:1:39: error: array index inf out of range [0, 3)");
  EXPECT_EQ(FirstError("surface s() { float a[3]; a[-1e30] = 1; }"),
            "e.sl:1:29: error: array index -1e+30 out of range [0, 3)");
  EXPECT_EQ(FirstError("surface s() { float x = normalize(1, 2); }"),
            "e.sl:1:25: error: no version of 'normalize' takes (float, float)");
  EXPECT_EQ(FirstError("surface s() { float x = nosuch(1); }"), "e.sl:1:25: error: unknown function 'nosuch'");
  EXPECT_EQ(FirstError("float f(float a) { return f(a); } surface s() { float x = f(1); }"),
            "e.sl:1:27: error: recursive call of 'f' (recursion is not allowed)");
  EXPECT_EQ(FirstError("float f() { extern float nothere; return nothere; } surface s() { float x = f(); }"),
            "e.sl:1:26: error: extern variable 'nothere' is not defined in an enclosing scope");
  EXPECT_EQ(FirstError("surface s() { float a[s]; }"), "e.sl:1:23: error: array size must be uniform");
  EXPECT_EQ(FirstError("surface s() { float x = \"a\" ? 1 : 2; }"),
            "e.sl:1:25: error: expected a float but found string");
}

TEST(Checker, UniformAssignedUnderVaryingConditionIsAnError) {
  EXPECT_EQ(FirstError("surface s() {\n  uniform float k = 0;\n  if (s > 0.5)\n    k = 1;\n}"),
            "e.sl:4:7: error: cannot assign to uniform variable 'k' under a varying condition");
  EXPECT_EQ(FirstError("surface s() { uniform float k = s; }"),
            "e.sl:1:29: error: cannot assign a varying value to uniform variable 'k'");
}

const Reg* FindLocal(const Program& p, const std::string& name) {
  for (const Reg& r : p.regs)
    if (r.kind == RegKind::Local && r.name == name) return &r;
  return nullptr;
}

TEST(Checker, UniformVaryingInference) {
  auto p = CompileShader("i.sl",
                         "surface s(float Kd = 1) {"
                         " float a = 1; a += Kd;"                 // stays uniform
                         " float b = 0; if (t > 0.5) b = 1;"      // varying: assigned under a varying if
                         " float c = a * 2; c = c + s;"           // varying: varying value
                         " float i; for (i = 0; i < 3; i += 1) a += 0; }");
  ASSERT_TRUE(p) << p.message();
  EXPECT_FALSE(FindLocal(*p, "a")->varying);
  EXPECT_TRUE(FindLocal(*p, "b")->varying);
  EXPECT_TRUE(FindLocal(*p, "c")->varying);
  EXPECT_FALSE(FindLocal(*p, "i")->varying);  // uniform loop counter
  EXPECT_FALSE(p->regs[size_t(p->FindReg("Kd", RegKind::Param))].varying);
}

TEST(Checker, ConstantFolding) {
  auto p = CompileShader("f.sl", "surface s(output float x = 0) { x = 2 * 3 + sin(0) - max(1, 4) / 2 + PI * 0; }");
  ASSERT_TRUE(p) << p.message();
  for (const Instr& in : p->code) {
    EXPECT_NE(in.op, Op::MulF);
    EXPECT_NE(in.op, Op::AddF);
    EXPECT_NE(in.op, Op::Call);
  }
  Shader sh(std::make_shared<Program>(*p));
  ASSERT_TRUE(sh.Run().ok());
  EXPECT_FLOAT_EQ(sh.Value("x")[0], 4);
}

TEST(Checker, ConstantConditionsCompileOneBranch) {
  auto p = CompileShader("f.sl", "#define DEBUG 0\nsurface s() { if (DEBUG) printf(\"x\"); else Ci = 1; }");
  ASSERT_TRUE(p) << p.message();
  for (const Instr& in : p->code) EXPECT_NE(in.op, Op::IfBegin);
  EXPECT_TRUE(p->calls.empty());
}

TEST(Checker, OverloadsByArgumentAndResultType) {
  auto p = CompileShader("o.sl", "surface s() { color c = noise(P); float f = noise(P); normal n = normalize(N);"
                                 " vector v = normalize(I); Ci = c * f + mix(color 0, color 1, 0.5); }");
  ASSERT_TRUE(p) << p.message();
  auto has = [&](const std::string& key) {
    for (auto& c : p->calls)
      if (c == key) return true;
    return false;
  };
  EXPECT_TRUE(has("noise(p)c"));
  EXPECT_TRUE(has("noise(p)f"));
  EXPECT_TRUE(has("normalize(n)n"));
  EXPECT_TRUE(has("normalize(v)v"));
}

TEST(Compiler, AppendixStyleShadersCompile) {
  CompileOptions opt;
  opt.defines = {{"SAMPLES", "4"}};
#ifdef SHL_DSO_DIR
  opt.pluginPath = {SHL_DSO_DIR};  // plugin calls typed by shadeop_sh's prototypes
#else
  opt.readPlugins = false;
#endif
  for (const char* f : {"bake_style.sl", "relight_style.sl", "light_style.sl", "plastic.sl"}) {
    std::string path = std::string(SHL_SOURCE_DIR) + "/tests/unit/sl/data/" + f;
    CompileOutput out = CompileFile(path, opt);
    for (auto& d : out.diagnostics) ADD_FAILURE() << out.files.Format(d);
    ASSERT_EQ(out.shaders.size(), 1u) << f;
    const Program& p = out.shaders[0];
    // The .slx text round-trips exactly.
    std::string text = WriteSlx(p);
    auto back = ReadSlx(text, "x.slx");
    ASSERT_TRUE(back) << back.message();
    EXPECT_EQ(WriteSlx(*back), text);
  }
  CompileOutput bake = CompileFile(std::string(SHL_SOURCE_DIR) + "/tests/unit/sl/data/bake_style.sl", opt);
  ASSERT_EQ(bake.shaders.size(), 1u);
  const Program& p = bake.shaders[0];
  bool sh = false, bake3d = false;
  for (const Instr& in : p.code) {
    if (in.op == Op::PluginCall && p.calls[size_t(in.b)].rfind("plugin:shadeop_SH(", 0) == 0) sh = true;
    if (in.op == Op::Call && p.calls[size_t(in.b)].rfind("bake3d(", 0) == 0) {
      bake3d = true;
      EXPECT_EQ(in.d, 1 + 4 + 2 * 17);  // result, 4 fixed arguments, 16 channels + "interpolate"
    }
  }
  EXPECT_TRUE(sh);
  EXPECT_TRUE(bake3d);
  EXPECT_EQ(p.plugins, std::vector<std::string>{"shadeop_sh"});
}

// A host whose rays hit on even samples and return direction (0, 0, 1).
class GatherHost : public ShadingHost {
 public:
  Status Gather(const GatherQuery& q, uint8_t* hit) override {
    for (const NamedArg& o : q.options)
      if (o.name == "ray:direction")
        for (int i = 0; i < q.n; ++i)
          if (q.mask[i]) o.out[i * 3] = 0, o.out[i * 3 + 1] = 0, o.out[i * 3 + 2] = 2;
    for (int i = 0; i < q.n; ++i) hit[i] = q.sample % 2 == 0;
    ++calls;
    return {};
  }
  Status Service(const std::string& fn, int n, const uint8_t* mask, const std::vector<NamedArg>& args,
                 std::vector<NamedArg>& options, float* out) override {
    if (fn != "bake3d") return ShadingHost::Service(fn, n, mask, args, options, out);
    channels = int(options.size()) - 1;
    firstCoeff = options[0].f[0];
    return {};
  }
  int calls = 0, channels = 0;
  float firstCoeff = 0;
};

TEST(Compiler, GatherWithOutputsRuns) {
  auto p = CompileShader("g.sl",
                         "surface g(output varying float hits = 0, misses = 0, z = 0) {"
                         " vector d = 0;"
                         " gather(\"illuminance\", P, N, PI / 2, 8, \"bias\", 0.1, \"ray:direction\", d) {"
                         "  hits += 1; } else { misses += 1; z += zcomp(normalize(d)); } }");
  ASSERT_TRUE(p) << p.message();
  GatherHost host;
  Shader sh(std::make_shared<Program>(*p));
  sh.SetGrid(3);
  sh.SetHost(&host);
  ASSERT_TRUE(sh.Run().ok());
  EXPECT_EQ(host.calls, 8);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(sh.Value("hits")[i], 4);
    EXPECT_EQ(sh.Value("misses")[i], 4);
    EXPECT_FLOAT_EQ(sh.Value("z")[i], 4);
  }
}

TEST(Compiler, GatherWithoutRayTracingIsAClearError) {
  auto p = CompileShader("g.sl", "surface g() { gather(\"illuminance\", P, N, PI, 4) { Ci = 1; } }");
  ASSERT_TRUE(p) << p.message();
  Shader sh(std::make_shared<Program>(*p));
  Status s = sh.Run();
  EXPECT_EQ(s.message(), "g.sl:1:15: gather: ray tracing not available in this renderer");
}

TEST(Slx, ReaderRejectsDamagedFiles) {
  auto p = CompileShader("r.sl", "surface r(float Kd = 1) { Ci = Kd * Cs; }");
  ASSERT_TRUE(p) << p.message();
  std::string good = WriteSlx(*p);
  EXPECT_TRUE(ReadSlx(good, "r.slx"));
  EXPECT_EQ(ReadSlx("slx 9\n", "r.slx").message(),
            "r.slx:1: unsupported .slx version 9 (expected 1; recompile the shader)");
  EXPECT_EQ(ReadSlx("hello", "r.slx").message(), "r.slx:1: not a .slx file");
  EXPECT_FALSE(ReadSlx(good.substr(0, good.size() / 2), "r.slx"));
  std::string bad = good;
  size_t at = bad.find("MulFT ");
  ASSERT_NE(at, std::string::npos);
  size_t end = bad.find(' ', at + 6);
  bad.replace(at + 6, end - (at + 6), "99999");
  auto r = ReadSlx(bad, "r.slx");
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("bad register"), std::string::npos) << r.message();
}

}  // namespace
}  // namespace shl::sl
