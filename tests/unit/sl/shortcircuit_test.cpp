// && || and ?: evaluate their right side / branches only on the points that
// need them: side effects and run-time errors on the other points must not
// happen.
#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "tests/unit/sl/slrun.h"

namespace shl::sl {
namespace {

// a[s] is out of range (a run-time error) for s >= 3.
const char* kArray = "uniform float a[3] = {10, 20, 30};";

TEST(ShortCircuit, AndSkipsRightSideWhereLeftIsFalse) {
  auto r = Exec(std::string("surface t(output varying float x = 0, y = 0) {") + kArray +
                " float b[3] = {0, 0, 0}; x = s < 3 && a[s] > 15; y = s < 3 && (b[s] = 1) > 0; }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) {
    EXPECT_EQ(r.F("x", i), i == 1 || i == 2 ? 1 : 0) << i;
    EXPECT_EQ(r.F("y", i), i < 3 ? 1 : 0) << i;
  }
}

TEST(ShortCircuit, OrSkipsRightSideWhereLeftIsTrue) {
  auto r = Exec(std::string("surface t(output varying float x = 0) {") + kArray +
                " x = s >= 3 || a[s] < 15; }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) EXPECT_EQ(r.F("x", i), i == 1 || i == 2 ? 0 : 1) << i;
}

TEST(ShortCircuit, SideEffectsHappenOnlyWhereEvaluated) {
  // The counter is incremented by the right side: once per point where it runs.
  auto r = Exec("surface t(output varying float c = 0, d = 0, e = 0) {"
                " float k = s > 4 && (c += 1) > 0;"
                " k = s > 4 || (d += 1) > 0;"
                " k = (s < 2 && (e += 1) > 0) || (s > 5 && (e += 10) > 0); }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) {
    EXPECT_EQ(r.F("c", i), i > 4 ? 1 : 0) << i;
    EXPECT_EQ(r.F("d", i), i > 4 ? 0 : 1) << i;
    EXPECT_EQ(r.F("e", i), i < 2 ? 1 : i > 5 ? 10 : 0) << i;
  }
}

TEST(ShortCircuit, UniformConditionSkipsEverywhere) {
  // k is a uniform parameter (not a constant): a[k + 5] would fail at run time.
  auto r = Exec(std::string("surface t(float k = 0; output varying float x = 0) {") + kArray +
                " x = k > 0 && a[k + 5] > 0; x += k < 1 || a[k + 5] > 0; }");
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.F("x", 3), 1);
}

TEST(ShortCircuit, ErrorStillRaisedWhereEvaluated) {
  auto r = Exec(std::string("surface t(output varying float x = 0) {") + kArray + " x = s < 4 && a[s] > 0; }");
  EXPECT_NE(r.error.find("array index 3 out of range"), std::string::npos) << r.error;
}

TEST(ShortCircuit, TernaryEvaluatesOnlyTheTakenBranch) {
  auto r = Exec(std::string("surface t(output varying float x = 0, c = 0, d = 0) {") + kArray +
                " x = s < 3 ? a[s] : -1;"
                " x += s < 5 ? (c = 1) : (d = 2); }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) {
    float first = i < 3 ? 10.f * (i + 1) : -1.f;
    EXPECT_EQ(r.F("x", i), first + (i < 5 ? 1 : 2)) << i;
    EXPECT_EQ(r.F("c", i), i < 5 ? 1 : 0) << i;
    EXPECT_EQ(r.F("d", i), i < 5 ? 0 : 2) << i;
  }
}

TEST(ShortCircuit, TernaryWidensAFloatBranch) {
  auto r = Exec("surface t(output varying float c = 0) {"
                " Ci = s < 2 ? (c = 0.5) : color(s, 2 * s, 3 * s);"
                " Oi = s < 2 ? color(1, 2, 3) : (c = 7); }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) {
    Vec3 ci = r.C("Ci", i), oi = r.C("Oi", i);
    EXPECT_EQ(ci, i < 2 ? Vec3(0.5f) : Vec3(i, 2 * i, 3 * i)) << i;
    EXPECT_EQ(oi, i < 2 ? Vec3(1, 2, 3) : Vec3(7)) << i;
    EXPECT_EQ(r.F("c", i), i < 2 ? 0.5f : 7) << i;
  }
}

TEST(ShortCircuit, TernaryConditionReadBeforeBranchesChangeIt) {
  auto r = Exec("surface t(output varying float k = 0, x = 0) {"
                " k = s < 4; x = k ? (k = 0) + 5 : (k = 1) + 7; }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) {
    EXPECT_EQ(r.F("x", i), i < 4 ? 5 : 8) << i;
    EXPECT_EQ(r.F("k", i), i < 4 ? 0 : 1) << i;
  }
}

TEST(ShortCircuit, PlainOperandsStillUseSingleInstructions) {
  // Nothing to skip: no IfBegin is generated.
  auto p = CompileShader("t.sl", "surface t(output varying float x = 0; float k = 1) {"
                                  " float y = s; x = (y > 2 && k) || y; x = y > 3 ? k : y; }");
  ASSERT_TRUE(p) << p.message();
  for (const Instr& in : p->code) EXPECT_NE(in.op, Op::IfBegin);
  auto r = Exec("surface t(output varying float x = 0, z = 0; float k = 1) {"
                " float y = s; x = (y > 2 && k) || y; z = y > 3 ? k : y; }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) {
    EXPECT_EQ(r.F("x", i), i > 0 ? 1 : 0) << i;
    EXPECT_EQ(r.F("z", i), i > 3 ? 1 : i) << i;
  }
}

TEST(ShortCircuit, ConstantLeftSideFoldsButChecksTheRightSide) {
  auto r = Exec("surface t(output varying float x = 0, y = 0) { x = 0 && s; y = 1 || s; x += 1 && s > 2; }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) {
    EXPECT_EQ(r.F("x", i), i > 2 ? 1 : 0) << i;
    EXPECT_EQ(r.F("y", i), 1) << i;
  }
  auto bad = CompileShader("t.sl", "surface t() { float x = 0 && nosuch; }");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("unknown variable 'nosuch'"), std::string::npos) << bad.message();
  auto bad2 = CompileShader("t.sl", "surface t() { float x = 1 ? 2 : nosuch; }");
  ASSERT_FALSE(bad2);
  EXPECT_NE(bad2.message().find("unknown variable 'nosuch'"), std::string::npos);
}

TEST(ShortCircuit, LoopConditionWithShortCircuit) {
  // while (i < 3 && a[i] < limit): a[3] would be out of range.
  auto r = Exec(std::string("surface t(output varying float n = 0) {") + kArray +
                " float i = 0; while (i < 3 && a[i] < 15 + s * 10) { i += 1; } n = i; }");
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < r.n; ++i) EXPECT_EQ(r.F("n", i), std::min(i + 1, 3)) << i;
}

TEST(ShortCircuit, RunMaskedPointsAreNeverEvaluated) {
  uint8_t mask[8] = {1, 1, 1, 0, 0, 0, 0, 0};
  auto r = Exec(std::string("surface t(output varying float x = 0) {") + kArray +
                " x = s >= 0 && a[s] > 0; }", 8, nullptr, mask);
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.F("x", 2), 1);
}

}  // namespace
}  // namespace shl::sl
