#include <gtest/gtest.h>

#include "shadeops/host/prototype.h"
#include "shadeops/host/shadeophost.h"

namespace shl::shadeop {
namespace {

TEST(Prototype, ClassicSignature) {
  auto p = ParsePrototype("float shadeop_SH_f (float, float, float, float)", Interface::Classic);
  ASSERT_TRUE(p) << p.message();
  EXPECT_EQ(p->name, "shadeop_SH_f");
  EXPECT_EQ(p->result.type, ValueType::Float);
  ASSERT_EQ(p->params.size(), 4u);
  for (const ParamType& t : p->params) {
    EXPECT_EQ(t.type, ValueType::Float);
    EXPECT_FALSE(t.isArray);
    EXPECT_EQ(t.detail, Detail::Unspecified);
  }
  EXPECT_EQ(p->ToString(), "float shadeop_SH_f(float, float, float, float)");
}

TEST(Prototype, IteratorQualifiersAndArrays) {
  auto p = ParsePrototype("uniform matrix getWorld2Eye(uniform string)", Interface::Iterator);
  ASSERT_TRUE(p) << p.message();
  EXPECT_EQ(p->result.detail, Detail::Uniform);
  EXPECT_EQ(p->result.type, ValueType::Matrix);
  ASSERT_EQ(p->params.size(), 1u);
  EXPECT_EQ(p->params[0].detail, Detail::Uniform);
  EXPECT_EQ(p->params[0].type, ValueType::String);

  auto q = ParsePrototype("void f(output varying float acc[16], vector[], normal n, color[3] c)",
                          Interface::Iterator);
  ASSERT_TRUE(q) << q.message();
  ASSERT_EQ(q->params.size(), 4u);
  EXPECT_TRUE(q->params[0].isOutput);
  EXPECT_EQ(q->params[0].detail, Detail::Varying);
  EXPECT_TRUE(q->params[0].isArray);
  EXPECT_EQ(q->params[0].arrayLength, 16);
  EXPECT_EQ(q->params[0].name, "acc");
  EXPECT_TRUE(q->params[1].isArray);
  EXPECT_EQ(q->params[1].arrayLength, 0);
  EXPECT_EQ(q->params[1].type, ValueType::Vector);
  EXPECT_EQ(q->params[2].name, "n");
  EXPECT_EQ(q->params[3].arrayLength, 3);
  EXPECT_EQ(q->ToString(), "void f(output varying float[16], vector[], normal, color[3])");

  auto none = ParsePrototype("float noise3()", Interface::Iterator);
  ASSERT_TRUE(none);
  EXPECT_TRUE(none->params.empty());
  auto v = ParsePrototype("float f(void)", Interface::Classic);
  ASSERT_TRUE(v);
  EXPECT_TRUE(v->params.empty());
}

TEST(Prototype, ErrorsNameTheColumn) {
  auto a = ParsePrototype("float f(float, quaternion)", Interface::Iterator);
  ASSERT_FALSE(a);
  EXPECT_EQ(a.message(), "prototype \"float f(float, quaternion)\": column 16: unknown type 'quaternion'");
  auto b = ParsePrototype("float f(float[])", Interface::Classic);
  ASSERT_FALSE(b);
  EXPECT_NE(b.message().find("arrays are not supported by the classic"), std::string::npos);
  EXPECT_FALSE(ParsePrototype("float f(float", Interface::Iterator));
  EXPECT_FALSE(ParsePrototype("float (float)", Interface::Iterator));
  EXPECT_FALSE(ParsePrototype("float f(void x)", Interface::Iterator));
  EXPECT_FALSE(ParsePrototype("float f(float) junk", Interface::Iterator));
  EXPECT_FALSE(ParsePrototype("float f(float[0])", Interface::Iterator));
  EXPECT_FALSE(ParsePrototype("", Interface::Iterator));
}

TEST(Prototype, MatchCost) {
  ParamType f;  // float, unspecified detail
  ArgType af;
  EXPECT_EQ(MatchCost(f, af), 0);
  ParamType uf;
  uf.detail = Detail::Uniform;
  EXPECT_EQ(MatchCost(uf, af), -1);  // varying into uniform
  af.varying = false;
  EXPECT_EQ(MatchCost(uf, af), 0);
  ParamType pt;
  pt.type = ValueType::Point;
  ArgType av;
  av.type = ValueType::Vector;
  EXPECT_EQ(MatchCost(pt, av), 1);
  EXPECT_EQ(MatchCost(pt, ArgType{}), 2);  // float promotes
  ArgType ac;
  ac.type = ValueType::Color;
  EXPECT_EQ(MatchCost(pt, ac), -1);
  ParamType arr;
  arr.isArray = true;
  ArgType a16;
  a16.isArray = true;
  a16.arrayLength = 16;
  EXPECT_EQ(MatchCost(arr, a16), 0);
  arr.arrayLength = 9;
  EXPECT_EQ(MatchCost(arr, a16), -1);
  EXPECT_EQ(MatchCost(arr, ArgType{}), -1);
  ParamType out;
  out.isOutput = true;
  EXPECT_EQ(MatchCost(out, ArgType{}), -1);  // not writeable
}

}  // namespace
}  // namespace shl::shadeop
