// The cost of lights: which surfaces' opacity needs their lights
// (sl/lightuse.h), and transmission hits shaded without the lights when it
// does not (shadow rays linear in the light count), with the lights when it
// does (the partial shadow of a sheet whose Oi is its ambient light).
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "renderer/sl/lightuse.h"
#include "tests/unit/reyes/raytest.h"
#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

using raytest::WriteShader;

bool OiNeedsLights(const std::string& body) {
  auto p = sl::CompileShader("t.sl", "surface t(float Kd = 1;) {\n" + body + "\n}\n");
  EXPECT_TRUE(p.has_value()) << (p.has_value() ? "" : p.message());
  return p.has_value() && sl::OutputDependsOnLights(*p, "Oi");
}

TEST(LightUse, OpacityOfTheStandardSurfacesNeedsNoLight) {
  // matte and plastic: Oi = Os, Ci lit.
  EXPECT_FALSE(OiNeedsLights("normal Nf = faceforward(normalize(N), I); Oi = Os;\n"
                             "Ci = Os * Cs * (ambient() + Kd * diffuse(Nf));"));
  EXPECT_FALSE(OiNeedsLights("normal Nf = faceforward(normalize(N), I); vector V = -normalize(I); Oi = Os;\n"
                             "Ci = Os * (Cs * diffuse(Nf) + specular(Nf, V, 0.1));"));
  // An illuminance loop that feeds Ci alone, an Oi from s and a condition on s.
  EXPECT_FALSE(OiNeedsLights("color c = 0; illuminance(P) { c += Cl; } Ci = c;\n"
                             "float o = s; if (t > 0.5) o = 1; Oi = o;"));
  // No Oi at all.
  EXPECT_FALSE(OiNeedsLights("Ci = diffuse(N);"));
}

TEST(LightUse, OpacityFromALightNeedsTheLights) {
  EXPECT_TRUE(OiNeedsLights("Oi = ambient();"));
  EXPECT_TRUE(OiNeedsLights("color d = diffuse(N); float x = comp(d, 0); Oi = x * Os;"));
  EXPECT_TRUE(OiNeedsLights("vector V = -normalize(I); Oi = specular(N, V, 0.1);"));
  // Through a condition, a loop over the lights, the count of lights.
  EXPECT_TRUE(OiNeedsLights("Oi = 1; if (comp(diffuse(N), 0) > 0.5) Oi = 0;"));
  EXPECT_TRUE(OiNeedsLights("Oi = 0; illuminance(P) { Oi += Cl; }"));
  EXPECT_TRUE(OiNeedsLights("float k = 0; illuminance(P) { k += 1; } Oi = k;"));
  EXPECT_TRUE(OiNeedsLights("color c = 0; illuminance(P) { c = Cl; } Oi = c;"));
  // The last light's Cl read after the loop; a light parameter.
  EXPECT_TRUE(OiNeedsLights("illuminance(P) { Ci = 0; } Oi = Cl;"));
  EXPECT_TRUE(OiNeedsLights("float f = 0; illuminance(P) { lightsource(\"intensity\", f); } Oi = f;"));
  // random() in a light loop moves every later call's values.
  EXPECT_TRUE(OiNeedsLights("color c = 0; illuminance(P) { c += random(); } Ci = c; Oi = random();"));
  // A return inside a light loop leaves the points out of what follows.
  EXPECT_TRUE(OiNeedsLights("illuminance(P) { if (comp(Cl, 0) > 0) return; } Oi = 0.5;"));
  // So does break 2 out of an enclosing loop (lit points skip Oi = 0).
  EXPECT_TRUE(OiNeedsLights("float i; Oi = 1; for (i = 0; i < 1; i += 1) { illuminance(P) { break 2; } Oi = 0; }"));
  // Options of a variadic call are its outputs: texture3d's channels, and
  // occlusion's "environmentcolor", here from inputs the lights made.
  EXPECT_TRUE(OiNeedsLights("color c = diffuse(N); float o = 0;\n"
                            "texture3d(\"x.ptc\", P, N, \"filterradius\", comp(c, 0), \"o\", o); Oi = o;"));
  EXPECT_TRUE(OiNeedsLights("color e = 0; float o = occlusion(P, N, 4, \"maxdist\", comp(diffuse(N), 0),"
                            " \"environmentcolor\", e); Oi = e;"));
}

// A ground at z = 0 lit by `lights` point lights at (0, 0, 2) whose shadows
// are traced, a sheet at z = 1 between whose surface is `sheet`; an ambient
// light of 0.5 on both. The ground sums Cl of its (non-ambient) lights.
std::string SheetScene(int lights, const std::string& sheet) {
  std::string world = "Attribute \"visibility\" \"int trace\" [1]\n"
                      "LightSource \"ambientlight\" 100 \"intensity\" [0.5]\n";
  for (int k = 0; k < lights; ++k)
    world += "LightSource \"rtpoint\" " + std::to_string(k + 1) + " \"from\" [0 0 2] \"intensity\" [" +
             std::to_string(1.0 / lights) + "]\n";
  const std::string above = "AttributeBegin\n" + sheet +
                            "\nTranslate 0 0 1\nPolygon \"P\" [-5 -5 0  5 -5 0  5 5 0  -5 5 0]\nAttributeEnd\n";
  return raytest::GroundView(world, "Surface \"lit\"", above);
}

void WriteSheetShaders() {
  WriteShader("rtpoint", R"(light rtpoint(point from = point(0, 0, 0); float intensity = 1) {
    illuminate(from) { Cl = intensity * (1 - shadow("raytrace", Ps)); } })");
  WriteShader("lit", R"(surface lit() { color c = 0; illuminance(P) { c += Cl; } Ci = c; Oi = 1; })");
  // Half opaque, lit by every light (its shading at a hit would trace them).
  WriteShader("halfsheet", R"(surface halfsheet() { Oi = 0.5; Ci = diffuse(normalize(N)); })");
  // As opaque as its ambient light is bright.
  WriteShader("ambientsheet", R"(surface ambientsheet() { Oi = ambient(); Ci = 0; })");
}

TEST(TransmissionHits, ShadowRaysGrowLinearlyWithTheLights) {
  WriteSheetShaders();
  int64_t rays[2] = {0, 0};
  const int counts[2] = {1, 4};
  for (int k = 0; k < 2; ++k) {
    FrameReport report;
    const Rendered r = RenderRib(SheetScene(counts[k], "Surface \"halfsheet\""), 0, nullptr, &report);
    ASSERT_EQ(r.error, "");
    // Each light passes half through the sheet: its share of 1, halved.
    EXPECT_NEAR(r.image.At(4, 4)[0], 0.5, 1e-5) << counts[k] << " lights";
    rays[k] = report.stats.rays;
  }
  // The sheet's hits are shaded for their Oi without the lights: one
  // shadow ray per ground point and light, none from the sheet's hits.
  ASSERT_GT(rays[0], 0);
  EXPECT_EQ(rays[1], 4 * rays[0]);
}

TEST(TransmissionHits, AnOpacityFromTheLightsRunsThemAtTheHits) {
  WriteSheetShaders();
  // The sheet's Oi is ambient() = 0.5 at its hits: half the light passes
  // (without the ambient light at the hits it would pass whole).
  const Rendered r = RenderRib(SheetScene(2, "Surface \"ambientsheet\""));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[0], 0.5, 1e-5);
}

// An area light's shadow rays hit a sheet whose Oi needs its lights: the
// sheet's shading at the hits runs the area light again (its own samples)
// inside the ground's evaluation of the same light; the ground still gets
// half the disk's form factor. (area_test.cpp's disk light and sheet.)
TEST(TransmissionHits, AnAreaLightsHitsLitByTheAreaLightItself) {
  WriteShader("irradiance",
              "surface irradiance() { color c = 0; normal n = normal(0, 0, 1);\n"
              "  illuminance(P, n, PI / 2) { c += Cl * (normalize(L) . n); }\n  Ci = c; Oi = 1; }\n");
  WriteShader("diskemit",
              "light diskemit(float area = 1) {\n"
              "  illuminate(P, N, PI / 2) { Cl = area * (normalize(L) . normalize(N)) / (L . L) / PI; } }\n");
  WriteShader("litsheet", R"(surface litsheet() { Oi = comp(ambient(), 0); Ci = diffuse(normalize(N)); })");
  const std::string above =
      "LightSource \"ambientlight\" 2 \"intensity\" [0.5]\n"
      "AttributeBegin\nAttribute \"light\" \"nsamples\" [64] \"string shadows\" [\"on\"]\nAreaLightSource \"diskemit\" 1 \"area\" [" +
      std::to_string(std::numbers::pi) + "]\nTranslate 0 0 0.8\nRotate 180 1 0 0\nDisk 0 1 360\nAttributeEnd\n"
      "AttributeBegin\nIlluminate 1 1\nAttribute \"visibility\" \"int transmission\" [1]\n"
      "Surface \"litsheet\"\nPolygon \"P\" [-3 -3 0.4  3 -3 0.4  3 3 0.4  -3 3 0.4]\nAttributeEnd\n";
  const Rendered r = RenderRib(raytest::GroundView("Attribute \"visibility\" \"int trace\" [1]\n" + above + "Illuminate 1 1\n",
                                                   "Surface \"irradiance\"", ""));
  ASSERT_EQ(r.error, "");
  for (int k = -4; k <= 4; k += 4) {
    const double x = 2.0 * k / 9;
    EXPECT_NEAR(r.image.At(4 + k, 4)[0], 0.5 * raytest::DiskFormFactor(1, 0.8, std::abs(x)), 0.02) << "at x " << x;
  }
}

}  // namespace
}  // namespace shl::reyes
