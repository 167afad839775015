// shBake.sl's loop with the real shadeop_sh.so: shProject, an accumulating
// shadeop (shadeophost.h's Resolved::accumulates), is called once over every
// sample of a chunk and its terms summed per point in sample order; the
// coefficients equal those of one call per sample bit for bit.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "renderer/sl/gatherwide.h"
#include "renderer/sl/vm.h"
#include "shadeops/host/shadeophost.h"

namespace shl::sl {
namespace {

// Every point's ray k goes along a direction of k and the point (some of
// them zero: shProject adds nothing for those) and hits when (i + k) % 4 == 0.
class DirectionHost : public ShadingHost {
 public:
  bool CanGatherBatch(const GatherQuery&) override { return true; }
  Status GatherBatch(const GatherQuery& q, int first, int count, GatherSamples& out) override {
    ++calls;
    const size_t n = size_t(q.n);
    out.first = first, out.count = count;
    out.hit.assign(size_t(count) * n, 0);
    out.outputs.assign(q.options.size(), {});
    out.onMiss.assign(q.options.size(), 1);
    for (int k = 0; k < count; ++k)
      for (size_t i = 0; i < n; ++i) out.hit[size_t(k) * n + i] = (int(i) + first + k) % 4 == 0;
    for (size_t j = 0; j < q.options.size(); ++j) {
      if (q.options[j].name != "ray:direction") continue;
      out.outputs[j].assign(size_t(count) * n * 3, 0.f);
      for (int k = 0; k < count; ++k)
        for (size_t i = 0; i < n; ++i) {
          const float s = float(first + k);
          float* v = &out.outputs[j][(size_t(k) * n + i) * 3];
          if ((first + k) % 9 == 4) continue;  // a zero direction
          v[0] = std::sin(s * 0.7f + float(i)), v[1] = std::cos(s * 0.3f), v[2] = 0.2f * float(i) - 0.5f;
        }
    }
    return {};
  }
  int calls = 0;
};

TEST(WideGatherPlugin, AccumulatingShadeopOverSamplesMatchesOneCallPerSample) {
  auto p = CompileShader("b.sl",
                         "plugin \"shadeop_sh\";\n"
                         "surface b(output varying float hits = 0; output varying float c[16] = {0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0}) {\n"
                         "  float coeffs[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};\n"
                         "  vector dir = 0; uniform float factor = 4 * PI / 300;\n"
                         "  gather(\"illuminance\", P, N, PI, 300, \"ray:direction\", dir) { hits += 1; }\n"
                         "  else { shProject(coeffs, normalize(dir), factor); }\n"
                         "  c = coeffs;\n"
                         "}\n");
  ASSERT_TRUE(p) << p.message();
  shadeop::PluginHost plugins({SHL_DSO_DIR});
  std::vector<float> results[2], hits[2];
  for (int wide = 0; wide < 2; ++wide) {
    SetWideGatherEnabled(wide == 1);
    DirectionHost host;
    Shader sh(std::make_shared<Program>(*p));
    sh.SetGrid(5);
    sh.SetHost(&host);
    ASSERT_TRUE(sh.SetPluginHost(&plugins).ok());
    std::vector<uint8_t> mask{1, 1, 0, 1, 1};
    Status st = sh.Run(mask.data());
    SetWideGatherEnabled(true);
    ASSERT_TRUE(st.ok()) << st.message();
    ParamValue c;
    ASSERT_TRUE(sh.Parameter("c", c));
    results[wide] = c.f;
    hits[wide].assign(sh.Value("hits"), sh.Value("hits") + 5);
  }
  EXPECT_EQ(results[0], results[1]);
  EXPECT_EQ(hits[0], hits[1]);
  EXPECT_EQ(hits[1][0], 75.f);  // samples 0, 4, ..., 296
  EXPECT_EQ(hits[1][2], 0.f);   // outside the run
  // coeff 0 is Y00 times the projected weight of the misses with a direction.
  int counted = 0;
  for (int k = 0; k < 300; ++k) counted += k % 4 != 0 && k % 9 != 4;
  EXPECT_NEAR(results[1][0], 0.28209479f * 4 * float(M_PI) / 300 * float(counted), 1e-4);
}

}  // namespace
}  // namespace shl::sl
