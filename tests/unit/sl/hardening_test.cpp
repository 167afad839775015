// Inputs that used to crash the compiler or flood its report: chains of
// inlined user functions, very long shader bodies, random bytes; and the
// error limit every phase reports through.
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "tests/unit/sl/slrun.h"

namespace shl::sl {
namespace {

// f0(v) = v, fk(v) = f(k-1)(v) + 1, and a surface that sets Ci = f(n-1)(s),
// so Ci = s + n - 1 at every point. Each call is inlined inside the return
// statement of its caller (the use-after-free of issue 11 at five levels).
std::string ChainedFunctions(int n) {
  std::string src = "float f0(float v) { return v; }\n";
  for (int k = 1; k < n; ++k)
    src += "float f" + std::to_string(k) + "(float v) { return f" + std::to_string(k - 1) + "(v) + 1; }\n";
  return src + "surface chain() { Ci = f" + std::to_string(n - 1) + "(s); }\n";
}

TEST(Hardening, ChainedUserFunctionsCompileAndRun) {
  for (int n : {5, 10, 30}) {
    SCOPED_TRACE(n);
    auto r = Exec(ChainedFunctions(n), 4);
    ASSERT_EQ(r.error, "");
    for (int i = 0; i < 4; ++i) EXPECT_EQ(r.C("Ci", i), Vec3(float(i + n - 1)));
  }
}

TEST(Hardening, FunctionsNestedInReturnsOfVoidAndColourFunctions) {
  // Results of several types through nested returns, with a varying condition.
  auto r = Exec(
      "float one(float v) { return v; }\n"
      "color two(float v) { if (v > 1) return color(one(v) * 2); return color(one(v)); }\n"
      "color three(float v) { return two(one(v)) + two(v); }\n"
      "surface s() { Ci = three(s); }\n",
      4);
  ASSERT_EQ(r.error, "");
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.C("Ci", i), Vec3(float(i > 1 ? 4 * i : 2 * i)));
}

// A surface with an output x whose body is `statement` `count` times.
std::string RepeatedBody(const std::string& declarations, const std::string& statement, int count) {
  std::string src = "surface longbody(output varying float x = 0) {\n" + declarations + "\n";
  for (int k = 0; k < count; ++k) src += statement + "\n";
  return src + "}\n";
}

TEST(Hardening, LongBodiesCompile) {
  auto r = Exec(RepeatedBody("", "x = x + 1;", 5000), 2);
  ASSERT_EQ(r.error, "");
  EXPECT_FLOAT_EQ(r.F("x", 0), 5000.f);
}

TEST(Hardening, ManyBadStatementsStopAtTheErrorLimitWithACount) {
  // 5000 errors, one per statement (y is unknown): 20 kept, the rest counted.
  CompileOutput out = CompileString("long.sl", RepeatedBody("", "x = y;", 5000));
  EXPECT_FALSE(out.ok());
  EXPECT_TRUE(out.shaders.empty());
  EXPECT_EQ(out.diagnostics.errors(), 5000);
  ASSERT_EQ(out.diagnostics.size(), size_t(Diagnostics::kLimit));
  EXPECT_EQ(out.diagnostics[0].ToString(), "long.sl:3:5: error: unknown variable 'y'");
  EXPECT_EQ(out.diagnostics[19].where.line, 22);
  EXPECT_EQ(out.diagnostics.DroppedSummary(), "... and 4980 more errors");
}

TEST(Hardening, RandomBytesGiveAShortReport) {
  std::mt19937 rng(11);
  std::string bytes(8000, '\0');
  for (char& c : bytes) c = char(rng());
  CompileOutput out = CompileString("random.sl", bytes);
  EXPECT_FALSE(out.ok());
  EXPECT_GT(out.diagnostics.errors(), 1000);
  EXPECT_EQ(out.diagnostics.size(), size_t(Diagnostics::kLimit));
  EXPECT_EQ(out.diagnostics.droppedErrors(), out.diagnostics.errors() - Diagnostics::kLimit);
  EXPECT_EQ(out.diagnostics.DroppedSummary(),
            "... and " + std::to_string(out.diagnostics.droppedErrors()) + " more errors");
}

TEST(Hardening, SourceLinesShownWithAnErrorHaveNoControlBytes) {
  CompileOutput out = CompileString("b.sl", "surface s() { Ci = \x1b[2J; }\n");
  ASSERT_FALSE(out.diagnostics.empty());
  EXPECT_EQ(out.files.Format(out.diagnostics[0]),
            "b.sl:1:20: error: unexpected character byte 27\n"
            "    surface s() { Ci = ?[2J; }\n"
            "                       ^");
}

TEST(Hardening, ParserErrorsAreCountedPastTheLimit) {
  // Before: the parser stopped at 20 errors and the rest went uncounted.
  CompileOutput out = CompileString("p.sl", RepeatedBody("", "x = ;", 100));
  EXPECT_EQ(out.diagnostics.errors(), 100);
  EXPECT_EQ(out.diagnostics.size(), size_t(Diagnostics::kLimit));
}

TEST(Diagnostics, KeepsTheFirstOfEachSeverityAndCountsTheRest) {
  Diagnostics d;
  for (int k = 0; k < 25; ++k) d.Error({"a.sl", k + 1, 1}, "bad");
  d.Warning({"a.sl", 30, 1}, "odd");
  EXPECT_EQ(d.errors(), 25);
  EXPECT_EQ(d.warnings(), 1);
  ASSERT_EQ(d.size(), 21u);
  EXPECT_EQ(d[19].where.line, 20);
  EXPECT_EQ(d[20].severity, Severity::Warning);
  EXPECT_EQ(d.DroppedSummary(), "... and 5 more errors");

  // Appending applies the receiver's limit and carries the other's counts.
  Diagnostics all;
  all.Warning({"b.sl", 1, 1}, "first");
  all.Append(d);
  EXPECT_EQ(all.errors(), 25);
  EXPECT_EQ(all.warnings(), 2);
  EXPECT_EQ(all.size(), 22u);
  EXPECT_EQ(all.droppedErrors(), 5);

  Diagnostics one;
  for (int k = 0; k < 21; ++k) one.Error({}, "e");
  for (int k = 0; k < 22; ++k) one.Warning({}, "w");
  EXPECT_EQ(one.DroppedSummary(), "... and 1 more error and 2 more warnings");
  one.Clear();
  EXPECT_TRUE(one.ok());
  EXPECT_TRUE(one.empty());
  EXPECT_EQ(one.DroppedSummary(), "");
}

}  // namespace
}  // namespace shl::sl
