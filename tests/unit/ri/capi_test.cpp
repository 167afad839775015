// The Ri C API: calls produce the same requests as their RIB, RiBegin(file)
// writes canonical RIB, parameter counts follow the primitive.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "renderer/ri/capi.h"
#include "renderer/ri/parser.h"
#include "renderer/ri/ri.h"
#include "tests/unit/ri/testutil.h"

namespace shl::ri {
namespace {

using test::Diagnostics;
using test::Recorder;

// The scene of thesis listing 2.1 through the C API.
void Listing21() {
  RiDisplay("sphere.tif", "file", "rgba", RI_NULL);
  RiFormat(512, 512, 1);
  RtFloat fov = 30;
  RiProjection("perspective", "fov", &fov, RI_NULL);
  RiWorldBegin();
  RtFloat intensity = 0.8f;
  RtLightHandle light = RiLightSource("basicLight1", "intensity", &intensity, RI_NULL);
  EXPECT_EQ(light, reinterpret_cast<RtLightHandle>(1));
  RiTransformBegin();
  RiTranslate(0, 0, 5);
  RiAttributeBegin();
  RiSurface("basicSurface", RI_NULL);
  RiSphere(1, -1, 1, 360, RI_NULL);
  RiAttributeEnd();
  RiTransformEnd();
  RiWorldEnd();
}

TEST(RiCApi, WritesTheSameRibAsTheParser) {
  auto path = std::filesystem::temp_directory_path() / ("shl_capi_" + std::to_string(::getpid()) + ".rib");
  RiBegin(path.string().c_str());
  Listing21();
  RiEnd();
  std::ifstream in(path);
  std::string written((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  EXPECT_EQ(written,
            "Display \"sphere.tif\" \"file\" \"rgba\"\nFormat 512 512 1\nProjection \"perspective\" \"fov\" [30]\n"
            "WorldBegin\n  LightSource \"basicLight1\" 1 \"intensity\" [0.8]\n  TransformBegin\n"
            "    Translate 0 0 5\n    AttributeBegin\n      Surface \"basicSurface\"\n      Sphere 1 -1 1 360\n"
            "    AttributeEnd\n  TransformEnd\nWorldEnd\n");
  // The parsed file of the listing yields the same requests.
  Recorder fromRib, fromC;
  FrontendOptions o;
  o.keepComments = false;
  ASSERT_TRUE(ParseRibFile(SHL_SOURCE_DIR "/tests/unit/ri/data/sphere.rib", fromRib, o).ok());
  RiBeginTarget(&fromC);
  Listing21();
  RiEnd();
  EXPECT_TRUE(fromRib.requests == fromC.requests);
}

TEST(RiCApi, ParameterCountsFollowThePrimitive) {
  Diagnostics diag;
  Recorder rec;
  RiBeginTarget(&rec);
  RtInt nverts[] = {3, 3};
  RtInt verts[] = {0, 1, 2, 0, 2, 3};
  RtFloat P[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  RtFloat u[] = {7, 8};
  RtFloat fv[] = {1, 2, 3, 4, 5, 6};
  RiPointsPolygons(2, nverts, verts, RI_P, P, "uniform float u", u, "facevarying float f", fv, RI_NULL);
  RtToken names[] = {"a.tx"};
  RiSurface("paint", "string tex", names, RI_NULL);
  RiPolygon(4, RI_P, P, RI_NULL);
  RiMotionBegin(2, 0.0, 1.0);
  RiTranslate(0, 0, 0);
  RiTranslate(1, 0, 0);
  RiMotionEnd();
  RiBasis(RiBSplineBasis, RI_BSPLINESTEP, RiBezierBasis, RI_BEZIERSTEP);
  RiPixelFilter(RiCatmullRomFilter, 4, 4);
  RtToken handle[] = {"key"};
  RtLightHandle key = RiLightSource("spot", RI_HANDLEID, handle, RI_NULL);
  RiIlluminate(key, 0);
  RtFloat bad = 1;
  RiSurface("plastic", "nosuch", &bad, RI_NULL);
  RiEnd();
    ASSERT_EQ(rec.requests.size(), 11u);  // the bad Surface is dropped
  auto& pp = rec.requests[0];
  EXPECT_EQ(pp.args[1].ints, (std::vector<int>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(pp.params.Find("P")->floats.size(), 12u);
  EXPECT_EQ(pp.params.Find("u")->floats, (std::vector<float>{7, 8}));
  EXPECT_EQ(pp.params.Find("f")->floats.size(), 6u);
  EXPECT_EQ(rec.requests[1].params.GetString("tex", ""), "a.tx");
  EXPECT_EQ(rec.requests[2].params.Find("P")->floats.size(), 12u);
  EXPECT_EQ(rec.requests[3].args[0].floats, (std::vector<float>{0, 1}));
  EXPECT_EQ(rec.requests[7].args[0].s, "b-spline");
  EXPECT_EQ(rec.requests[7].args[2].s, "bezier");
  EXPECT_EQ(rec.requests[8].args[0].s, "catmull-rom");
  EXPECT_EQ(rec.requests[9].args[1].s, "key");
  EXPECT_TRUE(rec.requests[9].params.empty());  // __handleid is the handle, not a parameter
  EXPECT_EQ(rec.requests[9].args[1].i, 0);      // a string handle
  // Illuminate names the light by its string handle.
  EXPECT_EQ(rec.requests[10].args[0], rec.requests[9].args[1]);
  ASSERT_EQ(diag.messages.size(), 1u);
  EXPECT_EQ(diag.messages[0], "RiSurface: error: Surface: undeclared parameter \"nosuch\"");
}

TEST(RiCApi, BlocksAreCheckedAndCallsOutsideBeginAreErrors) {
  Diagnostics diag;
  RiWorldBegin();  // no context
  ASSERT_EQ(diag.messages.size(), 1u);
  EXPECT_EQ(diag.messages[0], "RiWorldBegin: error: called outside RiBegin/RiEnd");
  Recorder rec;
  RiBeginTarget(&rec);
  RiAttributeBegin();
  RiTransformEnd();
  RiEnd();
  ASSERT_EQ(diag.messages.size(), 3u);
  EXPECT_EQ(diag.messages[1], "RiTransformEnd: error: TransformEnd: closes the AttributeBegin at RiAttributeBegin");
  EXPECT_EQ(diag.messages[2], "RiAttributeBegin: error: AttributeBegin: block not closed at the end of the input");
}

TEST(RiCApi, Filters) {
  EXPECT_FLOAT_EQ(RiBoxFilter(0.3f, 0.2f, 1, 1), 1);
  EXPECT_FLOAT_EQ(RiTriangleFilter(0.5f, 0, 2, 2), 0.5f);
  EXPECT_FLOAT_EQ(RiGaussianFilter(0, 0, 2, 2), 1);
  EXPECT_NEAR(RiGaussianFilter(1, 0, 2, 2), std::exp(-2.f), 1e-6);
  EXPECT_FLOAT_EQ(RiCatmullRomFilter(0, 0, 4, 4), 1);
  EXPECT_FLOAT_EQ(RiCatmullRomFilter(1, 0, 4, 4), 0);
  EXPECT_NEAR(RiSincFilter(0.5f, 0, 4, 4), 2 / 3.14159265f, 1e-6);
}

// Non-finite numbers from C never reach the target (the writer could not
// write them back as RIB, a renderer cannot use them).
TEST(RiCApi, NonFiniteValuesAreRefused) {
  Diagnostics diag;
  Recorder rec;
  RiBeginTarget(&rec);
  RiTranslate(INFINITY, 0, 0);
  RtFloat p[9] = {0, 0, 0, 1, 0, 0, 1, NAN, 0};
  RiPolygon(3, "P", p, RI_NULL);
  RiSphere(1, -1, 1, 360, RI_NULL);
  RiEnd();
  EXPECT_EQ(rec.Ids(), std::vector<RequestId>{RequestId::Sphere});
  ASSERT_EQ(diag.messages.size(), 2u);
  EXPECT_NE(diag.messages[0].find("Translate: argument 1 is infinite"), std::string::npos) << diag.messages[0];
  EXPECT_NE(diag.messages[1].find("Polygon: value 7 of parameter \"P\" is nan"), std::string::npos) << diag.messages[1];
}

}  // namespace
}  // namespace shl::ri
