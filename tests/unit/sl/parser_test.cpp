#include <gtest/gtest.h>

#include "renderer/sl/lexer.h"
#include "renderer/sl/parser.h"

namespace shl::sl {
namespace {

struct Parsed {
  SourceFiles files;
  Diagnostics diags;
  SourceFile file;
};

std::unique_ptr<Parsed> ParseText(const std::string& text, PreprocessOptions opt = {}) {
  auto p = std::make_unique<Parsed>();
  auto toks = Preprocess("t.sl", text, opt, p->files, p->diags);
  p->file = Parse(toks, p->diags);
  return p;
}

TEST(Lexer, NumbersStringsPunctuation) {
  Diagnostics d;
  auto t = Lex("a.sl", "x += 1.5e2 .5 \"a\\\"b\" ; // c\n/* d */ y", d);
  ASSERT_TRUE(d.empty());
  ASSERT_EQ(t.size(), 7u);
  EXPECT_EQ(t[1].text, "+=");
  EXPECT_DOUBLE_EQ(t[2].number, 150.0);
  EXPECT_DOUBLE_EQ(t[3].number, 0.5);
  EXPECT_EQ(t[4].text, "a\"b");
  EXPECT_EQ(t[6].text, "y");
  EXPECT_EQ(t[6].loc.line, 2);
  EXPECT_EQ(t[6].loc.column, 9);
  EXPECT_TRUE(t[6].lineStart);
}

TEST(Lexer, ErrorsHavePositions) {
  Diagnostics d;
  Lex("a.sl", "x\n  @ \"open", d);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].where.ToString(), "a.sl:2:3");
  EXPECT_EQ(d[1].message, "unterminated string literal");
}

TEST(Preprocessor, DefinesConditionalsAndFunctionMacros) {
  PreprocessOptions opt;
  opt.defines = {{"FROMCMD", "7"}};
  SourceFiles files;
  Diagnostics d;
  auto t = Preprocess("t.sl",
                      "#define N 3\n#define SQ(a) ((a)*(a))\n#ifdef N\nN SQ(2)\n#else\nbad\n"
                      "#endif\n#if defined(FROMCMD) && FROMCMD == 7\nok\n#endif\n#ifndef N\nno\n#endif\n",
                      opt, files, d);
  ASSERT_TRUE(d.empty()) << d[0].ToString();
  std::string joined;
  for (auto& k : t) joined += k.text + " ";
  EXPECT_EQ(joined, "3 ( ( 2 ) * ( 2 ) ) ok  ");
  EXPECT_EQ(t[1].loc.line, 4);  // expanded tokens point at the macro use
}

TEST(Preprocessor, RecursiveMacroTerminates) {
  SourceFiles files;
  Diagnostics d;
  auto t = Preprocess("t.sl", "#define A B\n#define B A\nA\n", {}, files, d);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].text, "A");
}

TEST(Preprocessor, MissingIncludeIsAnError) {
  auto p = ParseText("#include \"nothere.h\"\n");
  ASSERT_EQ(p->diags.size(), 1u);
  EXPECT_EQ(p->diags[0].where.ToString(), "t.sl:1:10");
}

TEST(Parser, ThesisStyleShader) {
  auto p = ParseText(R"(
plugin "shadeop_sh";
float getSHOcclusion(string Filename; vector Ln) {
  float coeff[16] = {0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0};
  extern normal N;
  extern point P;
  normal Nn = normalize(N);
  texture3d(Filename, P, Nn, "coeff_00", coeff[0], "coeff_01", coeff[1]);
  return shOcclusion(coeff, Ln);
}
surface shBake(string Filename = ""; output varying float __x = 0) {
  uniform float Samples = 16;
  float Theta[Samples*Samples];
  vector dir_sample = 0;
  float i = 0, hits = 0;
  gather("illuminance", P, N, PI, Samples*Samples, "distribution", "uniform",
         "ray:direction", dir_sample) {
    hits += 1;
  } else {
    Theta[i] = acos(dir_sample[2]);
    i += 1;
  }
  point from = point "shader" (0,0,0);
  color c = color "hsv" (0.5, 1, 1);
  illuminance("cat", P, N, PI/2) { Ci += Cl; }
  Ci = 1 - hits / (Samples*Samples);
  for (i = 0; i < 3; i += 1) { if (i > 1) break; else continue; }
}
light l1(float intensity = 1) { solar() Cl = intensity * color(1,1,1); }
light l2() { illuminate(point(0,0,0), vector(0,0,1), 0.5) { Cl = 1; } }
)");
  for (auto& d : p->diags) ADD_FAILURE() << p->files.Format(d);
  ASSERT_EQ(p->file.plugins.size(), 1u);
  ASSERT_EQ(p->file.functions.size(), 1u);
  ASSERT_EQ(p->file.shaders.size(), 3u);
  const auto& bake = *p->file.shaders[0];
  EXPECT_EQ(bake.shaderType, "surface");
  ASSERT_EQ(bake.params.size(), 2u);
  EXPECT_TRUE(bake.params[1].type.output);
  EXPECT_EQ(bake.params[1].type.detail, Detail::Varying);
  const auto& body = bake.body->body;
  ASSERT_GE(body.size(), 6u);
  EXPECT_EQ(body[1]->kind, Stmt::Decl);
  EXPECT_TRUE(body[1]->decls[0].isArray);
  EXPECT_EQ(body[1]->decls[0].arraySize->text, "*");
  EXPECT_EQ(body[4]->kind, Stmt::Gather);
  EXPECT_EQ(body[4]->args.size(), 9u);
  EXPECT_EQ(body[4]->body.size(), 2u);
  const Expr& from = *body[5]->decls[0].init;
  EXPECT_EQ(from.kind, Expr::Cast);
  EXPECT_EQ(from.space, "shader");
  EXPECT_EQ(from.kids[0]->kind, Expr::Tuple);
}

TEST(Parser, Precedence) {
  auto p = ParseText("surface s() { float a = 1 + 2 * 3 . 4 ^ 5 - -6; }");
  ASSERT_TRUE(p->diags.empty());
  const Expr& e = *p->file.shaders[0]->body->body[0]->decls[0].init;
  // ((1 + (2 * (3 . 4)) ^ 5) - (-6)) with ^ looser than *, '.' tighter than *
  ASSERT_EQ(e.text, "-");
  EXPECT_EQ(e.kids[1]->kind, Expr::Unary);
  EXPECT_EQ(e.kids[0]->text, "+");
  EXPECT_EQ(e.kids[0]->kids[1]->text, "^");
  EXPECT_EQ(e.kids[0]->kids[1]->kids[0]->text, "*");
  EXPECT_EQ(e.kids[0]->kids[1]->kids[0]->kids[1]->text, ".");
}

TEST(Parser, ErrorsWithPositionAndCaret) {
  auto p = ParseText("surface s() {\n  float a = 1 +;\n  a = 2;\n  b = (1,2);\n}\n");
  ASSERT_EQ(p->diags.size(), 2u);
  EXPECT_EQ(p->diags[0].ToString(), "t.sl:2:16: error: expected an expression but found ';'");
  EXPECT_EQ(p->files.Format(p->diags[0]),
            "t.sl:2:16: error: expected an expression but found ';'\n    "
            "  float a = 1 +;\n                   ^");
  EXPECT_EQ(p->diags[1].where.line, 4);
}

TEST(Parser, DeepNestingIsBounded) {
  std::string s = "surface s() { float a = " + std::string(5000, '(') + "1;}";
  auto p = ParseText(s);
  ASSERT_FALSE(p->diags.empty());
  EXPECT_NE(p->diags[0].message.find("nesting too deep"), std::string::npos);
}

}  // namespace
}  // namespace shl::sl
