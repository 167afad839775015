// gather() bodies run with samples as lanes (renderer/sl/gatherwide.h):
// the same values as the body run once per sample, bit for bit, and the
// sample-by-sample loop kept wherever a value flows between iterations in
// a way lanes cannot reproduce.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "renderer/sl/gatherwide.h"
#include "renderer/sl/vm.h"
#include "tests/unit/sl/chunkhost.h"

namespace shl::sl {
namespace {

// Rays hit where (point + 2 * sample) % 3 == 0; "ray:direction" (on hits
// and misses) is an irrational-looking direction of point and sample,
// "ray:length" (hits only, so the variable keeps its last hit's value on
// misses) is 1 + sample / 7 + point.
class LengthHost : public ChunkHost {
 protected:
  bool Hit(int point, int sample) const override { return (point + 2 * sample) % 3 == 0; }
  bool Gives(const std::string& name) const override { return name == "ray:direction" || name == "ray:length"; }
  bool OnMiss(const std::string& name) const override { return name == "ray:direction"; }
  void Output(const std::string& name, int point, int sample, float* v) const override {
    const float s = float(sample), p = float(point);
    if (name == "ray:length") v[0] = 1 + s / 7 + p;
    else v[0] = std::sin(s * 0.37f + p), v[1] = std::cos(s * 1.3f), v[2] = 0.25f + p;
  }
};

struct Shaded {
  std::vector<std::vector<float>> values;  // per output name, n * comps floats
};

Shaded Shade(const std::string& source, bool wide, int n, const std::vector<std::string>& names) {
  auto p = CompileShader("w.sl", source);
  EXPECT_TRUE(p) << p.message();
  Shaded r;
  if (!p) return r;
  LengthHost host;
  Shader sh(std::make_shared<Program>(*p));
  sh.SetGrid(n);
  sh.SetHost(&host);
  SetWideGatherEnabled(wide);
  std::vector<float> P(size_t(n) * 3), N(size_t(n) * 3);
  for (int i = 0; i < n; ++i) P[size_t(i) * 3] = float(i), N[size_t(i) * 3 + 2] = 1;
  EXPECT_TRUE(sh.SetGlobal("P", P.data()).ok());
  EXPECT_TRUE(sh.SetGlobal("N", N.data()).ok());
  std::vector<uint8_t> mask(size_t(n), 1);
  mask[1] = 0;  // a point outside the run keeps its values
  Status st = sh.Run(mask.data());
  SetWideGatherEnabled(true);
  EXPECT_TRUE(st.ok()) << st.message();
  for (const std::string& name : names) {
    int comps = 0;
    const float* v = sh.Value(name, &comps);
    EXPECT_NE(v, nullptr) << name;
    r.values.emplace_back(v, v + size_t(n) * size_t(comps));
  }
  return r;
}

// The plan of the first gather loop of `body` (a surface shader's code).
WideGatherPlan PlanOf(const std::string& source) {
  auto p = CompileShader("w.sl", source);
  EXPECT_TRUE(p) << p.message();
  if (!p) return {};
  for (size_t pc = 0; pc < p->code.size(); ++pc) {
    if (p->code[pc].op != Op::GatherNext) continue;
    // The hit flag and the variables of the options whose names have a colon.
    std::vector<int32_t> filled{p->code[pc].b};
    const Instr& begin = p->code[pc - 1];
    for (int k = 5; k + 1 < begin.b; k += 2) {
      const Reg& name = p->regs[size_t(p->args[size_t(begin.a + k)])];
      if (!name.sinit.empty() && name.sinit[0].find(':') != std::string::npos)
        filled.push_back(p->args[size_t(begin.a + k + 1)]);
    }
    return PlanWideGather(*p, pc, filled);
  }
  ADD_FAILURE() << "no gather loop";
  return {};
}

TEST(WideGather, SameValuesAsOneSampleAtATime) {
  // Carried sums (one instruction each), a private temporary per branch,
  // normalize(), a colour summed from components, and a hit-only output
  // read on misses (the last hit's value, from an earlier sample), whose
  // value after the loop is the last hit's too.
  const std::string source =
      "surface w(output varying float hits = 0, sum = 0, misses = 0, post = 0;"
      "          output varying color acc = 0) {"
      " float len = -1; vector dir = 0; float k = 0;"
      " gather(\"illuminance\", P, N, PI, 37, \"ray:length\", len, \"ray:direction\", dir) {"
      "   hits += 1; sum += len * 3;"
      " } else {"
      "   vector d = normalize(dir); misses += d . vector(0.3, 0.5, 0.7) + len;"
      "   acc += color(xcomp(d), ycomp(d), max(0, zcomp(d)));"
      " }"
      " post = xcomp(dir) * 2 + len;"
      "}";
  ASSERT_TRUE(PlanOf(source).ok) << PlanOf(source).why;
  const std::vector<std::string> names{"hits", "sum", "misses", "post", "acc"};
  const Shaded one = Shade(source, false, 7, names), wide = Shade(source, true, 7, names);
  ASSERT_EQ(one.values.size(), names.size());
  ASSERT_EQ(wide.values.size(), names.size());
  for (size_t v = 0; v < names.size(); ++v) EXPECT_EQ(one.values[v], wide.values[v]) << names[v];
  // Point 0 hits on samples 0, 3, 6, ..., 36: 13 hits; point 1 is outside the run.
  EXPECT_EQ(wide.values[0][0], 13.f);
  EXPECT_EQ(wide.values[0][1], 0.f);
  // The last sample (36) hits point 0: its length 1 + 36 / 7 and direction.
  EXPECT_FLOAT_EQ(wide.values[3][0], 2 * std::sin(36 * 0.37f) + 1 + 36.f / 7);
  // Point 2 last hits on sample 35 ((2 + 70) % 3 == 0) and misses on 36.
  EXPECT_FLOAT_EQ(wide.values[3][2], 2 * std::sin(36 * 0.37f + 2) + 1 + 35.f / 7 + 2);
}

TEST(WideGather, LoopsItCannotRunWideGiveTheSameValues) {
  // y is written in both branches and read after the loop: sample by sample.
  const std::string source =
      "surface w(output varying float hits = 0, y = 0) { float len = 0;"
      " gather(\"\", P, N, PI, 11, \"ray:length\", len) { hits += 1; y = len; } else { y = -1; } }";
  EXPECT_FALSE(PlanOf(source).ok);
  const Shaded one = Shade(source, false, 4, {"hits", "y"}), wide = Shade(source, true, 4, {"hits", "y"});
  EXPECT_EQ(one.values, wide.values);
}

TEST(WideGather, ChunksOfSamplesInOrder) {
  // 3 points x 20,000 samples: several chunks, each run over its samples at
  // once; the carried count and the last hit's length carry across chunks.
  const std::string source =
      "surface w(output varying float hits = 0, lensum = 0) {"
      " float len = 0;"
      " gather(\"\", P, N, PI / 2, 20000, \"ray:length\", len) { hits += 1; } else { lensum += len; } }";
  const Shaded one = Shade(source, false, 3, {"hits", "lensum"}), wide = Shade(source, true, 3, {"hits", "lensum"});
  EXPECT_EQ(one.values, wide.values);
  ASSERT_EQ(wide.values.size(), 2u);
  EXPECT_EQ(wide.values[0][2], 6666.f);  // (2 + 2k) % 3 == 0 for k = 2, 5, ..., 19,997
}

std::string Loop(const std::string& body, const std::string& before = "", const std::string& after = "") {
  return "surface w(output varying float x = 0) { float y = 0; uniform float u = 0; " + before +
         " gather(\"\", P, N, PI, 8) { " + body + " } " + after + " }";
}

TEST(WideGather, PlanKeepsTheLoopWhereValuesFlowBetweenSamples) {
  EXPECT_TRUE(PlanOf(Loop("x += 1; y = x;")).ok == false);  // x read by a second instruction
  EXPECT_TRUE(PlanOf(Loop("x = x * 2 + 1;")).ok == false);   // read by the multiply, written by the add
  EXPECT_TRUE(PlanOf(Loop("x += random();")).ok == false);   // random() counts calls per point
  EXPECT_TRUE(PlanOf(Loop("x += Du(y);")).ok == false);      // derivatives need the grid
  EXPECT_TRUE(PlanOf(Loop("if (x > 2) break; x += 1;")).ok == false);
  EXPECT_TRUE(PlanOf(Loop("float i; for (i = 0; i < 2; i += 1) x += 1;")).ok == false);
  EXPECT_TRUE(PlanOf(Loop("if (P[0] > 1) y = 1;", "", "x = y;")).ok == false);  // branch-only write, read after
  EXPECT_TRUE(PlanOf(Loop("if (P[0] > 1) y = 1; x += y;")).ok == false);  // y carried on the else points
  // Globals and output parameters are read by the host after the shader:
  // a write in the body is the last sample's, never dropped as a private.
  EXPECT_FALSE(PlanOf("surface w() { color c = 0; gather(\"illuminance\", P, N, PI / 2, 8, \"surface:Ci\", c) "
                      "{ Ci = c; } else { Ci = color(1, 0, 0); } }")
                   .ok);
  EXPECT_FALSE(PlanOf(Loop("x = P[0];")).ok);  // x is an output parameter
  // What can run over lanes: carried sums, private values, a top-level write read after.
  WideGatherPlan ok = PlanOf(Loop("y = P[0] * 2; x += y; vector d = normalize(N); x += d[2];", "", "x += y;"));
  EXPECT_FALSE(ok.ok) << "x is carried by two instructions";
  ok = PlanOf(Loop("float z = P[0] * 2; if (z > 1) { vector d = normalize(N); x += d[2] + z; }"));
  EXPECT_TRUE(ok.ok) << ok.why;
  int sliced = 0;
  for (uint8_t s : ok.sliced) sliced += s;
  EXPECT_EQ(sliced, 1);  // the add into x
  bool privateZ = false;
  for (const WideGatherPlan::Wide& w : ok.wide) privateZ |= w.kind == WideGatherPlan::Kind::Private;
  EXPECT_TRUE(privateZ);
}

}  // namespace
}  // namespace shl::sl
