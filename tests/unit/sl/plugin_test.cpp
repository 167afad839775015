// Plugin calls from the VM through the shadeop host, with our shadeop_sh.so.
#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"
#include "shadeops/host/shadeophost.h"

namespace shl::sl {
namespace {

TEST(Plugins, ShadeopShThroughTheVm) {
  auto p = CompileShader("p.sl",
                         "plugin \"shadeop_sh\";\n"
                         "surface t(output varying float y00 = 0, y10 = 0, occ = 0, proj = 0) {\n"
                         "  y00 = shadeop_SH(0, 0, s, 0);\n"
                         "  if (s > 0.5) y10 = shadeop_SH(1, 0, 0, 0);\n"
                         "  float c[16] = {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};\n"
                         "  occ = shOcclusion(c, vector(0, 0, 1));\n"
                         "  float acc[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};\n"
                         "  shProject(acc, vector(0, 0, 1), 2);\n"
                         "  proj = acc[2];\n"
                         "}\n");
  ASSERT_TRUE(p) << p.message();
  shadeop::PluginHost host({SHL_DSO_DIR});
  Shader sh(std::make_shared<Program>(*p));
  sh.SetGrid(4);
  float s[4] = {0, 0.3f, 0.6f, 0.9f};
  ASSERT_TRUE(sh.SetGlobal("s", s).ok());
  Status bound = sh.SetPluginHost(&host);
  ASSERT_TRUE(bound.ok()) << bound.message();
  Status r = sh.Run();
  ASSERT_TRUE(r.ok()) << r.message();
  const float Y00 = 0.28209479f, Y10 = 0.48860251f;  // 1/(2 sqrt(pi)), sqrt(3/(4 pi))
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(sh.Value("y00")[i], Y00, 1e-5);
    EXPECT_NEAR(sh.Value("y10")[i], s[i] > 0.5f ? Y10 : 0.f, 1e-5) << i;  // run mask honoured
    EXPECT_NEAR(sh.Value("occ")[i], Y00, 1e-5);
    EXPECT_NEAR(sh.Value("proj")[i], 2 * Y10, 1e-4);  // weight * Y_1^0(+z)
  }
}

TEST(Plugins, MissingPluginOrFunctionIsReported) {
  auto p = CompileShader("p.sl", "plugin \"nosuchplugin\"; surface t() { float x = f(1); }");
  ASSERT_TRUE(p) << p.message();
  shadeop::PluginHost host({SHL_DSO_DIR});
  Shader sh(std::make_shared<Program>(*p));
  Status s = sh.SetPluginHost(&host);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("nosuchplugin"), std::string::npos) << s.message();
  auto q = CompileShader("q.sl", "plugin \"shadeop_sh\"; surface t() { float x = nosuchfunction(1); }");
  ASSERT_TRUE(q) << q.message();
  Shader sq(std::make_shared<Program>(*q));
  Status s2 = sq.SetPluginHost(&host);
  EXPECT_FALSE(s2.ok());
  EXPECT_NE(s2.message().find("nosuchfunction"), std::string::npos) << s2.message();
}

}  // namespace
}  // namespace shl::sl
