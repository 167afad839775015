// Shading stages around the surface: displacement (P moved, normals
// recomputed, the displacement bound), atmosphere, imager, matte, the
// renderer state shaders query (attribute, option, rendererinfo, screen /
// raster / NDC), light categories and __nondiffuse / __nonspecular, area
// lights and DSO shadeops, against closed forms.
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "renderer/reyes/displacement.h"
#include "renderer/reyes/query.h"
#include "tests/unit/reyes/reyestest.h"
#include "tests/unit/sl/services_testutil.h"

namespace shl::reyes {
namespace {

using sl::testing::Recorder;

// Orthographic 64x64 view of [-2,2]^2: 16 pixels per unit.
std::string Ortho() {
  return "Format 64 64 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -2 2 -2 2\n"
         "PixelSamples 4 4\nPixelFilter \"box\" 1 1\n";
}

double Coverage(const Image& img) {
  double s = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) s += img.At(x, y)[3];
  return s;
}

// Writes a shader source into the directory the test renders search first.
void WriteShader(const std::string& name, const std::string& source) {
  std::ofstream(TestDir() + name + ".sl") << source;
}

struct Rendering {
  Rendered r;
  std::vector<std::string> messages;
};
Rendering RenderRecorded(const std::string& rib) {
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  Rendering out{RenderRib(rib), {}};
  out.messages = rec.messages;
  return out;
}

// Renders rib, expecting no error and no warning.
Rendered RenderClean(const std::string& rib) {
  Rendering out = RenderRecorded(rib);
  EXPECT_TRUE(out.r.error.empty()) << out.r.error;
  EXPECT_TRUE(out.messages.empty()) << out.messages[0];
  return std::move(out.r);
}

// Pixel centre (px, py) of the 64x64 orthographic view in scene units.
double SceneX(int px) { return -2 + 4 * (px + 0.5) / 64; }
double SceneY(int py) { return 2 - 4 * (py + 0.5) / 64; }

// ---- displacement ----------------------------------------------------------

TEST(Displacement, ASphereDisplacedAlongNCoversTheDiskOfTheLargerRadius) {
  WriteShader("grow", "displacement grow(float amount = 0.1) { P += normalize(N) * amount; N = calculatenormal(P); }\n");
  for (const char* amount : {"0.1", "0.25"}) {
    Rendered out = RenderClean(Ortho() + "WorldBegin\nAttribute \"displacementbound\" \"sphere\" [" + amount +
                                   "]\nDisplacement \"grow\" \"float amount\" " + amount +
                                   "\nSurface \"constant\"\nTranslate 0 0 5\nSphere 1 -1 1 360\nWorldEnd\n");
    ASSERT_TRUE(out.error.empty());
    const double r = 1 + std::stod(amount);
    EXPECT_NEAR(Coverage(out.image), kPi * r * r * 256, kPi * r * r * 256 * 0.01) << amount;
  }
}

// The displaced normal seen through a surface that shows -N.z: on a sphere
// of radius R (1.1 outward, 0.9 when ReverseOrientation turns N inward) the
// unit normal at (x, y) has |z| = sqrt(R^2 - r^2) / R; calculatenormal(P)
// in the shader and the renderer's own recomputation (N left alone, and Ng)
// agree with each other and with the Orientation.
TEST(Displacement, NormalsAreRecomputedFromTheMovedPointsWithTheOrientation) {
  WriteShader("push", "displacement push() { P += normalize(N) * 0.1; }\n");
  WriteShader("pushcalc", "displacement pushcalc() { P += normalize(N) * 0.1; N = calculatenormal(P); }\n");
  WriteShader("showz", "surface showz() { Oi = 1; Ci = 0.5 - 0.5 * zcomp(normalize(N)); }\n");
  WriteShader("showng", "surface showng() { Oi = 1; Ci = 0.5 - 0.5 * zcomp(normalize(Ng)); }\n");
  for (const char* disp : {"push", "pushcalc"})
    for (const char* surf : {"showz", "showng"})
      for (bool reverse : {false, true}) {
        Rendered out = RenderClean(Ortho() + "WorldBegin\nAttribute \"displacementbound\" \"sphere\" [0.1]\n" +
                                       "ShadingInterpolation \"smooth\"\n" + (reverse ? "ReverseOrientation\n" : "") +
                                       "Displacement \"" + disp + "\"\nSurface \"" + surf +
                                       "\"\nTranslate 0 0 5\nSphere 1 -1 1 360\nWorldEnd\n");
        ASSERT_TRUE(out.error.empty());
        const double R = reverse ? 0.9 : 1.1;
        double worst = 0;
        int checked = 0;
        for (int py = 0; py < 64; ++py)
          for (int px = 0; px < 64; ++px) {
            const double x = SceneX(px), y = SceneY(py), rr = x * x + y * y;
            if (rr > 0.8 * R * R) continue;  // the silhouette mixes in the background
            const double nz = std::sqrt(R * R - rr) / R * (reverse ? 1 : -1);
            worst = std::max(worst, std::abs(out.image.At(px, py)[0] - (0.5 - 0.5 * nz)));
            ++checked;
          }
        EXPECT_GT(checked, 0.95 * kPi * 0.8 * R * R * 256);
        // Forward differences give each point the normal half a micropolygon
        // (1/32 unit) away: at most about 0.02 where the sphere turns fastest,
        // where pieces dice at their own rate (micropolygons of up to a
        // pixel there, 1.1 once displaced; one rate for the whole sphere
        // made them smaller), up to about 0.027.
        EXPECT_LT(worst, 0.03) << disp << " " << surf << (reverse ? " reversed" : "");
      }
}

// Centre 3.1, just right of the view (x <= 2 plus a pixel of filter margin):
// only the displacement brings its left side (radius 1.3) into view.
TEST(Displacement, TheBoundKeepsGeometryThatDisplacementBringsIntoView) {
  WriteShader("grow", "displacement grow(float amount = 0.1) { P += normalize(N) * amount; N = calculatenormal(P); }\n");
  const std::string scene = "Displacement \"grow\" \"float amount\" 0.3\nSurface \"constant\"\nTranslate 3.1 0 5\n"
                            "Sphere 1 -1 1 360\nWorldEnd\n";
  Rendered bound = RenderClean(Ortho() + "WorldBegin\nAttribute \"displacementbound\" \"sphere\" [0.3]\n" + scene);
  ASSERT_TRUE(bound.error.empty());
  // The circular segment of radius 1.3 beyond the chord at distance 1.1.
  const double R = 1.3, d = 1.1, segment = R * R * std::acos(d / R) - d * std::sqrt(R * R - d * d);
  EXPECT_NEAR(Coverage(bound.image), segment * 256, segment * 256 * 0.05);
  // Without the bound the sphere is culled before it is displaced.
  Rendering none = RenderRecorded(Ortho() + "WorldBegin\n" + scene);
  ASSERT_TRUE(none.r.error.empty()) << none.r.error;
  EXPECT_EQ(Coverage(none.r.image), 0.0);
}

TEST(Displacement, BeyondTheBoundIsOneWarningNamingTheShader) {
  WriteShader("grow", "displacement grow(float amount = 0.1) { P += normalize(N) * amount; N = calculatenormal(P); }\n");
  Rendering out = RenderRecorded(Ortho() + "WorldBegin\nAttribute \"displacementbound\" \"sphere\" [0.05]\n"
                                 "Displacement \"grow\" \"float amount\" 0.2\nSurface \"constant\"\nTranslate 0 0 5\n"
                                 "Sphere 1 -1 1 360\nTranslate 0 0 1\nSphere 1.5 -1.5 1.5 360\nWorldEnd\n");
  ASSERT_TRUE(out.r.error.empty()) << out.r.error;
  ASSERT_EQ(out.messages.size(), 1u);
  EXPECT_NE(out.messages[0].find("Displacement \"grow\": moves points by up to "), std::string::npos)
      << out.messages[0];
  EXPECT_NE(out.messages[0].find("beyond its displacementbound (0.05)"), std::string::npos) << out.messages[0];
}

TEST(Displacement, TheBoundSphereBecomesTheBoxOfItsEllipsoidInCameraSpace) {
  Attributes a;
  a.displacement = std::make_shared<ShaderBinding>();
  a.displacementBound = 0.5;
  const Xform m = Xform::Scale(2, 3, 4);
  DVec3 pad = DisplacementPad(a, m);
  EXPECT_NEAR(pad.x, 1.0, 1e-12);
  EXPECT_NEAR(pad.y, 1.5, 1e-12);
  EXPECT_NEAR(pad.z, 2.0, 1e-12);
  // Scaled along x by 2, then turned 90 degrees about z: the long axis is y.
  pad = DisplacementPad(a, Xform::Scale(2, 1, 1).Then(Xform::Rotate(90, DVec3(0, 0, 1))));
  EXPECT_NEAR(pad.x, 0.5, 1e-12);
  EXPECT_NEAR(pad.y, 1.0, 1e-12);
  // A bound given in another space uses that space, not the object's.
  a.boundInObject = false;
  a.cameraFromBoundSpace = Xform::Scale(3, 3, 3);
  pad = DisplacementPad(a, m);
  EXPECT_NEAR(pad.x, 1.5, 1e-12);
  EXPECT_NEAR(pad.z, 1.5, 1e-12);
}

// ---- atmosphere, imager, matte ---------------------------------------------

const char* kRedPlaneAt2 = "Surface \"constant\"\nColor [1 0 0]\nPolygon \"P\" [-1 -1 2  1 -1 2  1 1 2  -1 1 2]\n";

TEST(Atmosphere, FogAndDepthcueBlendTowardsTheirBackgroundByTheirFormulas) {
  // fog: d = 1 - exp(-length(I) / distance); orthographic I = (0, 0, z).
  Rendered fog = RenderClean(Ortho() + "WorldBegin\nAtmosphere \"fog\" \"distance\" 1.5 \"background\" [0 0 1]\n" +
                                 kRedPlaneAt2 + "WorldEnd\n");
  ASSERT_TRUE(fog.error.empty());
  const double d = 1 - std::exp(-2 / 1.5);
  const float* p = fog.image.At(32, 32);
  EXPECT_NEAR(p[0], 1 - d, 1e-5);
  EXPECT_NEAR(p[1], 0, 1e-6);
  EXPECT_NEAR(p[2], d, 1e-5);
  EXPECT_NEAR(p[3], 1, 1e-6);
  EXPECT_EQ(fog.image.At(2, 2)[3], 0.f);  // no surface: no atmosphere
  // depthcue: linear in depth between mindistance and maxdistance.
  Rendering cue = RenderRecorded(Ortho() + "WorldBegin\nAtmosphere \"depthcue\" \"mindistance\" 1 \"maxdistance\" 5 "
                                 "\"background\" [0 1 0]\n" + kRedPlaneAt2 + "WorldEnd\n");
  ASSERT_TRUE(cue.r.error.empty()) << cue.r.error;
  p = cue.r.image.At(32, 32);
  EXPECT_NEAR(p[0], 0.75, 1e-5);
  EXPECT_NEAR(p[1], 0.25, 1e-5);
}

TEST(Atmosphere, InteriorAndExteriorAreStoredWithOneWarningEach) {
  Rendering out = RenderRecorded(Ortho() + "WorldBegin\nInterior \"fog\"\nExterior \"fog\"\nInterior \"fog\"\n" +
                                 kRedPlaneAt2 + "WorldEnd\n");
  ASSERT_TRUE(out.r.error.empty()) << out.r.error;
  ASSERT_EQ(out.messages.size(), 2u);
  EXPECT_NE(out.messages[0].find("Interior: volume shaders"), std::string::npos) << out.messages[0];
  EXPECT_NE(out.messages[1].find("Exterior: volume shaders"), std::string::npos) << out.messages[1];
  EXPECT_NEAR(out.r.image.At(32, 32)[0], 1, 1e-6);  // not applied
}

// ---- shader groups -----------------------------------------------------------

// Layer 1 writes a ramp in s to an output and leaves Ci = 0.25; layer 2 adds
// the connected ramp times a connected uniform gain to the Ci it inherits.
void WriteLayerShaders() {
  WriteShader("rampout",
              "surface rampout(output varying color Cout = 0; output uniform float k = 0) {\n"
              "  Cout = color(s, 0, 1 - s); k = 0.5; Ci = 0.25; Oi = 1; }\n");
  WriteShader("addin", "surface addin(varying color Cin = 1; uniform float gain = 1) { Ci += Cin * gain; Oi = 1; }\n");
}

const char* kSquare = "Patch \"bilinear\" \"P\" [-2 2 2  2 2 2  -2 -2 2  2 -2 2]\nWorldEnd\n";

void ExpectLayeredRamp(const Image& img) {
  for (int px : {2, 20, 40, 61}) {
    const double s = (px + 0.5) / 64;
    const float* c = img.At(px, 32);
    EXPECT_NEAR(c[0], 0.25 + 0.5 * s, 0.02) << px;
    EXPECT_NEAR(c[1], 0.25, 1e-5) << px;
    EXPECT_NEAR(c[2], 0.25 + 0.5 * (1 - s), 0.02) << px;
  }
}

TEST(ShaderLayers, LaterLayersSeeCiAndConnectedOutputs) {
  WriteLayerShaders();
  const std::string layers =
      "ShaderLayer \"surface\" \"rampout\" \"one\"\nShaderLayer \"surface\" \"addin\" \"two\"\n"
      "ConnectShaderLayers \"surface\" \"one\" \"Cout\" \"two\" \"Cin\"\n"
      "ConnectShaderLayers \"surface\" \"one\" \"k\" \"two\" \"gain\"\n";
  // Aqsis' spelling (no group brackets) and PRMan's.
  ExpectLayeredRamp(RenderClean(Ortho() + "WorldBegin\n" + layers + kSquare).image);
  ExpectLayeredRamp(
      RenderClean(Ortho() + "WorldBegin\nShaderGroupBegin\n" + layers + "ShaderGroupEnd\n" + kSquare).image);
  // Into a global, as Aqsis' example feeds a texture layer into matte's Cs.
  WriteShader("showcs", "surface showcs() { Ci = Cs; Oi = 1; }\n");
  const Image cs = RenderClean(Ortho() + "WorldBegin\nShaderLayer \"surface\" \"rampout\" \"one\"\n"
                                         "ShaderLayer \"surface\" \"showcs\" \"two\"\n"
                                         "ConnectShaderLayers \"surface\" \"one\" \"Cout\" \"two\" \"Cs\"\n" + kSquare)
                       .image;
  EXPECT_NEAR(cs.At(40, 32)[0], (40 + 0.5) / 64, 0.02);
  EXPECT_NEAR(cs.At(40, 32)[2], 1 - (40 + 0.5) / 64, 0.02);
  // A Surface afterwards replaces the whole group.
  const Rendered plain = RenderClean(Ortho() + "WorldBegin\n" + layers + "Surface \"addin\" \"gain\" 0\n" + kSquare);
  EXPECT_NEAR(plain.image.At(20, 32)[1], 0, 1e-6);  // Ci starts at 0, nothing added
}

TEST(ShaderLayers, BadConnectionsAreOneWarningEach) {
  WriteLayerShaders();
  Rendering out = RenderRecorded(
      Ortho() + "WorldBegin\nShaderLayer \"surface\" \"rampout\" \"one\"\nShaderLayer \"surface\" \"addin\" \"two\"\n"
                "ConnectShaderLayers \"surface\" \"one\" \"Cout\" \"three\" \"Cin\"\n"
                "ConnectShaderLayers \"surface\" \"two\" \"Cin\" \"one\" \"Cout\"\n"
                "ConnectShaderLayers \"surface\" \"one\" \"k\" \"two\" \"Cin\"\n" + kSquare);
  ASSERT_TRUE(out.r.error.empty()) << out.r.error;
  ASSERT_EQ(out.messages.size(), 3u);
  EXPECT_NE(out.messages[0].find("no layer \"three\""), std::string::npos) << out.messages[0];
  EXPECT_NE(out.messages[1].find("can only feed the layers after it"), std::string::npos) << out.messages[1];
  EXPECT_NE(out.messages[2].find("differ in type"), std::string::npos) << out.messages[2];
  // Unconnected: layer two adds its default Cin = 1 times gain 1 to 0.25.
  EXPECT_NEAR(out.r.image.At(20, 32)[1], 1.25, 1e-5);
}

TEST(Imager, BackgroundFillsWhereThereIsNoGeometry) {
  Rendered out = RenderClean(Ortho() + "Imager \"background\" \"background\" [0.2 0.4 0.6]\nWorldBegin\n"
                                 "Surface \"constant\"\nColor [1 0 0]\nOpacity [0.5 0.5 0.5]\n"
                                 "Polygon \"P\" [-1 -1 2  1 -1 2  1 1 2  -1 1 2]\nWorldEnd\n");
  ASSERT_TRUE(out.error.empty());
  const float* bg = out.image.At(3, 60);
  EXPECT_NEAR(bg[0], 0.2, 1e-6);
  EXPECT_NEAR(bg[1], 0.4, 1e-6);
  EXPECT_NEAR(bg[2], 0.6, 1e-6);
  EXPECT_NEAR(bg[3], 1, 1e-6);
  // Half-transparent red over the background: 0.5 red + 0.5 background.
  const float* mid = out.image.At(32, 32);
  EXPECT_NEAR(mid[0], 0.5 + 0.5 * 0.2, 1e-5);
  EXPECT_NEAR(mid[1], 0.5 * 0.4, 1e-5);
  EXPECT_NEAR(mid[2], 0.5 * 0.6, 1e-5);
  EXPECT_NEAR(mid[3], 1, 1e-6);
}

TEST(Matte, MatteObjectsHideWhatIsBehindWithoutColourOrAlpha) {
  // A matte square in front of the left half of a red plane, and one behind
  // its right half (hidden by it).
  Rendered out = RenderClean(Ortho() + "WorldBegin\nSurface \"constant\"\nColor [1 0 0]\n"
                                 "Polygon \"P\" [-1.5 -1.5 2  1.5 -1.5 2  1.5 1.5 2  -1.5 1.5 2]\n"
                                 "AttributeBegin\nMatte 1\nColor [0 1 0]\n"
                                 "Polygon \"P\" [-1.5 -1 1  0 -1 1  0 1 1  -1.5 1 1]\n"
                                 "Polygon \"P\" [0 -1 3  1.5 -1 3  1.5 1 3  0 1 3]\nAttributeEnd\nWorldEnd\n");
  ASSERT_TRUE(out.error.empty());
  for (int k = 0; k < 4; ++k) EXPECT_EQ(out.image.At(16, 32)[k], 0.f) << k;  // the hole
  const float* right = out.image.At(48, 32);
  EXPECT_NEAR(right[0], 1, 1e-6);
  EXPECT_NEAR(right[1], 0, 1e-6);
  EXPECT_NEAR(right[3], 1, 1e-6);
  EXPECT_NEAR(out.image.At(16, 10)[0], 1, 1e-6);  // red above the matte square
  // Coverage: the plane's 3x3 units minus the 1.5x2 hole.
  EXPECT_NEAR(Coverage(out.image), (9 - 3) * 256, 1e-2);
}

// ---- attribute(), option(), rendererinfo(), spaces -------------------------

// A surface that shows one query as its colour (unknown names leave -1).
const char* kQuerySurface = R"(surface query(string what = "") {
  color c = -1;
  float f = -1;
  string str = "";
  if (what == "foo") attribute("user:foo", f);
  if (what == "rate") attribute("ShadingRate", f);
  if (what == "sides") attribute("Sides", f);
  if (what == "bound") attribute("displacementbound:sphere", f);
  if (what == "aspect") option("FrameAspectRatio", f);
  if (what == "bar") option("user:bar", f);
  if (what == "missing") attribute("user:missing", f);
  if (what == "format") option("Format", c);
  if (what == "name") { attribute("identifier:name", str); f = str == "ball" ? 1 : 0; }
  if (what == "renderer") { rendererinfo("renderer", str); f = str == "shlight" ? 1 : 0; }
  Oi = 1;
  Ci = what == "format" ? c : color(f, f, f);
})";

TEST(Query, ShadersReadAttributesOptionsAndRendererInfo) {
  WriteShader("query", kQuerySurface);
  struct Case {
    const char* what;
    float expected[3];
  } cases[] = {{"foo", {2.5f, 2.5f, 2.5f}},      {"rate", {0.5f, 0.5f, 0.5f}}, {"sides", {1, 1, 1}},
               {"bound", {0.25f, 0.25f, 0.25f}}, {"aspect", {1.5f, 1.5f, 1.5f}}, {"bar", {7, 7, 7}},
               {"missing", {-1, -1, -1}},        {"format", {24, 16, 1}},      {"name", {1, 1, 1}},
               {"renderer", {1, 1, 1}}};
  for (const Case& c : cases) {
    Rendered out = RenderClean(
        std::string("Format 24 16 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\n"
                    "Option \"user\" \"float bar\" [7]\nWorldBegin\nAttribute \"user\" \"float foo\" [2.5]\n"
                    "Attribute \"identifier\" \"name\" [\"ball\"]\nAttribute \"displacementbound\" \"sphere\" [0.25]\n"
                    "ShadingRate 0.5\nSides 1\nSurface \"query\" \"string what\" \"") + c.what +
        "\"\nPolygon \"P\" [-2 -2 1  -2 2 1  2 2 1  2 -2 1]\nWorldEnd\n");
    ASSERT_TRUE(out.error.empty());
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(out.image.At(12, 8)[k], c.expected[k], 1e-6) << c.what << " " << k;
  }
}

TEST(Query, TheHostAnswersArraysAndUnknownNames) {
  FrameShading frame;
  frame.options.crop[0] = 0.25f, frame.options.crop[3] = 0.5f;
  frame.options.xRes = 640, frame.options.yRes = 480;
  ri::ParamList params;
  ri::Param& p = params.Add("bar", ri::Declaration{ri::StorageClass::Uniform, ri::ParamType::String, 1});
  p.strings = {"x"};
  StoreQueryValues("user", params, frame.options.userOptions);
  Attributes a;
  Host host(frame, Xform{}, nullptr);
  host.SetAttributes(&a);
  std::vector<float> f;
  std::vector<std::string> s;
  ASSERT_TRUE(host.Query("option", "CropWindow", f, s));
  EXPECT_EQ(f, (std::vector<float>{0.25f, 1, 0, 0.5f}));
  ASSERT_TRUE(host.Query("option", "FrameAspectRatio", f, s));
  EXPECT_FLOAT_EQ(f[0], 640.f / 480);
  ASSERT_TRUE(host.Query("option", "Shutter", f, s));
  EXPECT_EQ(f, (std::vector<float>{0, 0}));
  ASSERT_TRUE(host.Query("option", "user:bar", f, s));
  EXPECT_EQ(s, (std::vector<std::string>{"x"}));
  ASSERT_TRUE(host.Query("attribute", "displacementbound:coordinatesystem", f, s));
  EXPECT_EQ(s, (std::vector<std::string>{"object"}));
  EXPECT_FALSE(host.Query("attribute", "user:nothing", f, s));
  EXPECT_FALSE(host.Query("option", "nothing", f, s));
  ASSERT_TRUE(host.Query("rendererinfo", "version", f, s));
  EXPECT_EQ(f.size(), 4u);
}

// Perspective, fov 90, a plane at z = 2 across the view, Clipping 1 3:
// raster x, y are the pixel position, NDC the same over the resolution,
// screen z = far (z - near) / (z (far - near)) = 0.75.
TEST(Spaces, RasterNdcAndScreenAreTheCamerasProjection) {
  WriteShader("spaces", R"(surface spaces(float which = 0) {
    point r = transform("raster", P), n = transform("NDC", P), s = transform("screen", P);
    point back = transform("raster", "current", r);
    Oi = 1;
    if (which == 0) Ci = color(xcomp(r) / 48, ycomp(r) / 32, zcomp(s));
    else if (which == 1) Ci = color(xcomp(n), ycomp(n), zcomp(n));
    else Ci = color(xcomp(s), ycomp(s), length(back - P));
  })");
  for (int which = 0; which < 3; ++which) {
    Rendered out = RenderClean("Format 48 32 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" 90\n"
                                   "PixelSamples 4 4\nHider \"hidden\" \"jitter\" 0\nPixelFilter \"box\" 1 1\nClipping 1 3\nWorldBegin\n"
                                   "ShadingInterpolation \"smooth\"\nSurface \"spaces\" \"float which\" " +
                                   std::to_string(which) + "\nPolygon \"P\" [-5 -5 2  5 -5 2  5 5 2  -5 5 2]\nWorldEnd\n");
    ASSERT_TRUE(out.error.empty());
    double worst = 0;
    for (int py = 0; py < 32; ++py)
      for (int px = 0; px < 48; ++px) {
        const float* v = out.image.At(px, py);
        // The screen window of a 3:2 frame is [-1.5, 1.5] x [-1, 1].
        const double sx = -1.5 + 3 * (px + 0.5) / 48, sy = 1 - 2 * (py + 0.5) / 32;
        const double e[3][3] = {{(px + 0.5) / 48, (py + 0.5) / 32, 0.75},
                                {(px + 0.5) / 48, (py + 0.5) / 32, 0.75},
                                {sx, sy, 0}};
        for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(v[k] - e[which][k]));
      }
    EXPECT_LT(worst, 2e-3) << which;
  }
}

// ---- light categories, __nondiffuse / __nonspecular, area lights ------------

// A distant light straight along +z (onto a plane facing the camera) with
// the message parameters the surfaces filter by.
const char* kTaggedLight = R"(light tagged(float intensity = 1; color lightcolor = 1;
    string __category = ""; float __nondiffuse = 0; float __nonspecular = 0) {
  solar(vector(0, 0, 1), 0) { Cl = intensity * lightcolor; }
})";

// Sums Cl over an illuminance loop of a category, leaving out lights whose
// __nondiffuse is set (which = 1), or gives diffuse() (2) or specular() (3).
const char* kCategorySurface = R"(surface bycategory(string cat = ""; float which = 0) {
  color c = 0;
  normal Nf = faceforward(normalize(N), I);
  if (which == 0) {
    illuminance(cat, P, Nf, PI / 2) { c += Cl; }
  } else if (which == 1) {
    illuminance(P, Nf, PI / 2) {
      float nd = 0;
      lightsource("__nondiffuse", nd);
      if (nd == 0) c += Cl;
    }
  } else if (which == 2) {
    c = diffuse(Nf);
  } else {
    c = specular(Nf, -normalize(I), 0.1);
  }
  Oi = 1;
  Ci = c;
})";

TEST(Lights, CategoriesAndNondiffuseNonspecularSelectTheLights) {
  WriteShader("tagged", kTaggedLight);
  WriteShader("bycategory", kCategorySurface);
  const std::string lights =
      "LightSource \"tagged\" 1 \"intensity\" 0.25 \"lightcolor\" [1 0 0] \"string __category\" \"key\"\n"
      "LightSource \"tagged\" 2 \"intensity\" 0.5 \"lightcolor\" [0 1 0] \"string __category\" \"fill,rim\" "
      "\"float __nondiffuse\" 1\n"
      "LightSource \"tagged\" 3 \"intensity\" 0.125 \"lightcolor\" [0 0 1] \"float __nonspecular\" 1\n";
  struct Case {
    const char* cat;
    int which;
    float expected[3];
  } cases[] = {{"", 0, {0.25f, 0.5f, 0.125f}},  {"key", 0, {0.25f, 0, 0}},   {"rim", 0, {0, 0.5f, 0}},
               {"-key", 0, {0, 0.5f, 0.125f}}, {"nothing", 0, {0, 0, 0}},    {"", 1, {0.25f, 0, 0.125f}},
               {"", 2, {0.25f, 0, 0.125f}},    {"", 3, {0.25f, 0.5f, 0}}};
  for (const Case& c : cases) {
    Rendered out = RenderClean(Ortho() + "WorldBegin\n" + lights + "Surface \"bycategory\" \"string cat\" \"" +
                                   c.cat + "\" \"float which\" " + std::to_string(c.which) +
                                   "\nPolygon \"P\" [-1 -1 2  1 -1 2  1 1 2  -1 1 2]\nWorldEnd\n");
    ASSERT_TRUE(out.error.empty());
    // The plane faces the light head on: N.L = 1, and the half vector is N.
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(out.image.At(32, 32)[k], c.expected[k], 1e-5) << c.cat << " " << c.which << " " << k;
  }
}

TEST(Lights, AnAreaLightSourceLightsLikeALightAndItsGeometryRenders) {
  // The light's list is an attribute: Illuminate turns it on again after its block.
  const char* world = R"(WorldBegin
AttributeBegin
  AreaLightSource "distantlight" 1 "from" [0 0 0] "to" [0 0 1] "intensity" 0.5
  Surface "constant"
  Polygon "P" [-1.5 1.5 3  1.5 1.5 3  1.5 1.8 3  -1.5 1.8 3]
AttributeEnd
Illuminate 1 1
Surface "matte" "Ka" 0 "Kd" 1
Polygon "P" [-1 -1 2  1 -1 2  1 1 2  -1 1 2]
WorldEnd
)";
  Rendered out = RenderClean(Ortho() + world);
  ASSERT_TRUE(out.error.empty());
  EXPECT_NEAR(out.image.At(32, 32)[0], 0.5, 1e-5);  // Kd * intensity * N.L
  EXPECT_NEAR(out.image.At(32, 6)[0], 1, 1e-6);     // the light's own geometry
}

// ---- DSO shadeops -------------------------------------------------------------

TEST(Plugins, ShadersCallShadeopsFromTheShaderSearchPath) {
  WriteShader("shcall", "plugin \"shadeop_sh\";\nsurface shcall() { Oi = 1; Ci = shadeop_SH(0, 0, s, 0); }\n");
  Rendered out = RenderClean(Ortho() + "Option \"searchpath\" \"shader\" [\"" SHL_DSO_DIR ":&\"]\nWorldBegin\n"
                                 "Surface \"shcall\"\nPolygon \"P\" [-1 -1 2  1 -1 2  1 1 2  -1 1 2]\nWorldEnd\n");
  ASSERT_TRUE(out.error.empty());
  EXPECT_NEAR(out.image.At(32, 32)[0], 0.28209479, 1e-5);  // Y_0^0 = 1 / (2 sqrt(pi))
  // Without the plugin's directory the shader cannot run: one error, no grids.
  Rendering missing = RenderRecorded(Ortho() + "WorldBegin\nSurface \"shcall\"\n"
                                     "Polygon \"P\" [-1 -1 2  1 -1 2  1 1 2  -1 1 2]\nWorldEnd\n");
  ASSERT_FALSE(missing.messages.empty());
  EXPECT_NE(missing.messages[0].find("shadeop_sh"), std::string::npos) << missing.messages[0];
}

}  // namespace
}  // namespace shl::reyes
