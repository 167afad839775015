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
#include "tests/unit/sl/chunkhost.h"
#include "shadeops/host/shadeophost.h"

namespace shl::sl {
namespace {

// Every point's ray k goes along a direction of k and the point (some of
// them zero: shProject adds nothing for those) and hits when (i + k) % 4 == 0.
class DirectionHost : public ChunkHost {
 protected:
  bool Hit(int point, int sample) const override { return (point + sample) % 4 == 0; }
  bool Gives(const std::string& name) const override { return name == "ray:direction"; }
  bool OnMiss(const std::string&) const override { return true; }
  void Output(const std::string&, int point, int sample, float* v) const override {
    if (sample % 9 == 4) return;  // a zero direction
    const float s = float(sample);
    v[0] = std::sin(s * 0.7f + float(point)), v[1] = std::cos(s * 0.3f), v[2] = 0.2f * float(point) - 0.5f;
  }
};

TEST(WideGatherPlugin, AccumulatingShadeopOverSamplesMatchesOneCallPerSample) {
  // shBake.sl's visibility loop, its output array the coefficients.
  const char* const source = R"(plugin "shadeop_sh";
surface b(output varying float hits = 0; output varying float c[16] = {0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0}) {
  float coeffs[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  vector dir = 0; uniform float factor = 4 * PI / 300;
  gather("illuminance", P, N, PI, 300, "ray:direction", dir) { hits += 1; }
  else { shProject(coeffs, normalize(dir), factor); }
  c = coeffs;
})";
  auto p = CompileShader("b.sl", source);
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
