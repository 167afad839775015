// RIB written for other renderers: undeclared shader parameters handed to
// the target untyped, unknown Attribute/Option parameters skipped with one
// warning, integer arrays written as integral floats.
#include <gtest/gtest.h>

#include "renderer/ri/parser.h"
#include "renderer/ri/writer.h"
#include "tests/unit/ri/testutil.h"

namespace shl::ri {
namespace {

using test::Diagnostics;
using test::Recorder;

Status Parse(std::string_view rib, Recorder& rec) {
  FrontendOptions o;
  o.keepComments = false;
  return ParseRibString(rib, rec, o, "test.rib");
}

std::string Write(const std::vector<RiRequest>& requests) {
  std::string out;
  RibWriter w(&out, {});
  for (auto& r : requests) w.Request(r);
  EXPECT_TRUE(w.Close().ok());
  return out;
}

TEST(RiCompat, UndeclaredShaderParametersReachTheTargetUntyped) {
  for (const char* request : {"Surface", "Displacement", "Atmosphere", "Interior", "Exterior", "Imager", "Deformation"}) {
    Diagnostics diag;
    Recorder rec;
    const std::string rib = std::string(request) +
                            " \"s\" \"Kd\" 0.5 \"tint\" [1 0 0.25] \"map\" \"a.tx\" \"names\" [\"x\" \"y\"] \"one\" 2\n";
    ASSERT_TRUE(Parse(rib, rec).ok()) << rib;
    EXPECT_TRUE(diag.messages.empty()) << diag.messages[0];
    ASSERT_EQ(rec.requests.size(), 1u);
    const ParamList& p = rec.requests[0].params;
    ASSERT_EQ(p.size(), 5u);
    EXPECT_FALSE(p.Find("Kd")->untyped);  // predeclared: keeps its type
    const Param* tint = p.Find("tint");
    EXPECT_TRUE(tint->untyped);
    EXPECT_EQ(tint->floats, (std::vector<float>{1, 0, 0.25f}));
    EXPECT_EQ(p.Find("map")->strings, std::vector<std::string>{"a.tx"});
    EXPECT_EQ(p.Find("map")->decl.type, ParamType::String);
    EXPECT_EQ(p.Find("names")->strings, (std::vector<std::string>{"x", "y"}));
    EXPECT_EQ(p.Find("one")->floats, std::vector<float>{2});
  }
  for (const char* request : {"LightSource", "AreaLightSource"}) {
    Recorder rec;
    ASSERT_TRUE(Parse(std::string(request) + " \"l\" 1 \"shadowcolor\" [0 0 1]\n", rec).ok());
    ASSERT_EQ(rec.requests[0].params.size(), 1u);
    EXPECT_EQ(rec.requests[0].params.Find("shadowcolor")->floats.size(), 3u);
  }
}

TEST(RiCompat, CatribWritesUntypedParametersBackAsWritten) {
  Recorder rec;
  ASSERT_TRUE(Parse("Imager \"background\" \"color\" [0.2 0.4 0.6] \"tag\" \"x\"\n", rec).ok());
  const std::string once = Write(rec.requests);
  EXPECT_EQ(once, "Imager \"background\" \"color\" [0.2 0.4 0.6] \"tag\" [\"x\"]\n");
  Recorder again;
  ASSERT_TRUE(Parse(once, again).ok());
  EXPECT_EQ(Write(again.requests), once);
}

TEST(RiCompat, UnknownAttributeAndOptionParametersWarnOnceAndTheRestApplies) {
  Diagnostics diag;
  Recorder rec;
  const char* rib =
      "Attribute \"light\" \"nothere\" [\"on\"]\n"
      "Attribute \"identifier\" \"bogus\" [1 2] \"name\" \"thing\"\n"
      "Attribute \"light\" \"nothere\" [\"off\"]\n"
      "Option \"limits\" \"zthreshold\" [0.5 0.5 0.5] \"gridsize\" 16\n"
      "Sphere 1 -1 1 360 \"nosuch\" 3\n";
  ASSERT_TRUE(Parse(rib, rec).ok());
  ASSERT_EQ(rec.requests.size(), 5u);  // every request delivered
  EXPECT_TRUE(rec.requests[0].params.empty());
  ASSERT_EQ(rec.requests[1].params.size(), 1u);
  EXPECT_EQ(rec.requests[1].params.GetString("name", ""), "thing");
  EXPECT_EQ(rec.requests[3].params.GetInt("gridsize", 0), 16);
  EXPECT_TRUE(rec.requests[4].params.empty());
  ASSERT_EQ(diag.messages.size(), 4u);  // the repeated "nothere" is not warned twice
  EXPECT_EQ(diag.messages[0], "test.rib:1:19: warning: Attribute: unknown parameter \"nothere\" of \"light\", skipped");
  EXPECT_EQ(diag.messages[1], "test.rib:2:24: warning: Attribute: unknown parameter \"bogus\" of \"identifier\", skipped");
  EXPECT_EQ(diag.messages[2], "test.rib:4:17: warning: Option: unknown parameter \"zthreshold\" of \"limits\", skipped");
  EXPECT_EQ(diag.messages[3], "test.rib:5:19: warning: Sphere: unknown parameter \"nosuch\", skipped");
}

TEST(RiCompat, IntegerArraysAcceptIntegralFloats) {
  Recorder rec;
  ASSERT_TRUE(Parse("PointsPolygons [3.0] [0 1.0 2.] \"P\" [0 0 0 1 0 0 1 1 0]\n"
                    "Option \"limits\" \"bucketsize\" [16.0 8.0] \"gridsize\" 64.0\n"
                    "Format 64.0 48 1\n",
                    rec)
                  .ok());
  ASSERT_EQ(rec.requests.size(), 3u);
  EXPECT_EQ(rec.requests[0].args[0].ints, std::vector<int>{3});
  EXPECT_EQ(rec.requests[0].args[1].ints, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(rec.requests[1].params.Find("bucketsize")->ints, (std::vector<int>{16, 8}));
  EXPECT_EQ(rec.requests[1].params.Find("gridsize")->ints, std::vector<int>{64});
  EXPECT_EQ(rec.requests[2].args[0].i, 64);
}

TEST(RiCompat, SubdivisionMeshTagsMayBeLeftOut) {
  Recorder rec;
  ASSERT_TRUE(Parse("SubdivisionMesh \"catmull-clark\" [3 3 3 3] [0 1 3  1 2 3  2 0 3  2 1 0]\n"
                    "  \"P\" [1 0 0  -0.5 1 0  -0.5 -1 0  0 0 1]\n",
                    rec)
                  .ok());
  ASSERT_EQ(rec.requests.size(), 1u);
  const RiRequest& r = rec.requests[0];
  EXPECT_TRUE(r.args[3].strings.empty());
  EXPECT_TRUE(r.args[4].ints.empty());
  EXPECT_EQ(r.params.Find("P")->floats.size(), 12u);
  // The tags given as one bare string are still a parse error, not a parameter.
  Recorder bad;
  EXPECT_FALSE(Parse("SubdivisionMesh \"catmull-clark\" [3] [0 1 2] \"P\" \"crease\"\n", bad).ok());
}

}  // namespace
}  // namespace shl::ri