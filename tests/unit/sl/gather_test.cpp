// gather() outputs into array elements and components, not only variables.
#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"

namespace shl::sl {
namespace {

// Rays hit on even samples; "ray:length" is 10 + sample, "ray:direction"
// is (point index, sample, 1).
class Host : public ShadingHost {
 public:
  Status Gather(const GatherQuery& q, uint8_t* hit) override {
    for (const NamedArg& o : q.options)
      for (int i = 0; i < q.n; ++i) {
        if (!q.mask[i]) continue;
        if (o.name == "ray:length") o.out[i] = 10.f + float(q.sample);
        if (o.name == "ray:direction") o.out[i * 3] = float(i), o.out[i * 3 + 1] = float(q.sample), o.out[i * 3 + 2] = 1;
      }
    for (int i = 0; i < q.n; ++i) hit[i] = q.sample % 2 == 0;
    return {};
  }
};

TEST(Gather, OutputsToElementsAndComponents) {
  auto p = CompileShader("g.sl",
                         "surface g(output varying float hitlen = 0, misslen = 0, dx = 0, dy = 0) {"
                         " float len[2] = {0, 0}; vector dirs[3] = {0, 0, 0}; point q = 0;"
                         " gather(\"\", P, N, PI / 2, 4, \"ray:length\", len[1], \"ray:direction\", dirs[2]) {"
                         "   hitlen += len[1]; dx += xcomp(dirs[2]); dy += ycomp(dirs[2]);"
                         " } else { misslen += len[1]; }"
                         " gather(\"\", P, N, PI / 2, 2, \"ray:length\", q[1]) { hitlen += 1000 * ycomp(q); } }");
  ASSERT_TRUE(p) << p.message();
  Host host;
  Shader sh(std::make_shared<Program>(*p));
  sh.SetGrid(3);
  sh.SetHost(&host);
  Status st = sh.Run();
  ASSERT_TRUE(st.ok()) << st.message();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(sh.Value("hitlen")[i], 10 + 12 + 1000 * 10) << i;  // samples 0 and 2; then sample 0 of the second
    EXPECT_EQ(sh.Value("misslen")[i], 11 + 13) << i;             // outputs reach the miss branch too
    EXPECT_EQ(sh.Value("dx")[i], 2.f * i) << i;
    EXPECT_EQ(sh.Value("dy")[i], 0 + 2) << i;
  }
}

TEST(Gather, OutputMustBeAnLvalue) {
  auto p = CompileShader("g.sl", "surface g() { float a = 0; gather(\"\", P, N, 1, 1, \"ray:length\", a + 1) { } }");
  ASSERT_FALSE(p);
  EXPECT_NE(p.message().find("must be a variable, array element or component"), std::string::npos) << p.message();
}

}  // namespace
}  // namespace shl::sl
