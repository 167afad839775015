// The colour-returning tracing shadeops in shrender (traceshadeops.h):
// trace(), transmission(), shadow("raytrace"), ray-traced indirectdiffuse(),
// and gather()'s options and outputs, against closed forms.
#include <cmath>
#include <fstream>
#include <mutex>
#include <numbers>

#include <gtest/gtest.h>

#include "renderer/reyes/renderer.h"
#include "renderer/ri/parser.h"
#include "tests/unit/reyes/raytest.h"
#include "tests/unit/reyes/reyestest.h"
#include "util/error.h"
#include "util/imageio.h"

namespace shl::reyes {
namespace {

using raytest::Warnings;
using raytest::DiskFormFactor;
using raytest::WriteShader;

// The ground square of raytest::GroundView, everything in the world
// visible to rays.
std::string GroundView(const std::string& surface, const std::string& above) {
  return raytest::GroundView("Attribute \"visibility\" \"int trace\" [1]\n", surface, above);
}

// A large square at world height z with the given attributes (behind the
// ground as the camera sees it).
std::string Sheet(float z, const std::string& attributes) {
  return "AttributeBegin\n" + attributes + "\nTranslate 0 0 " + std::to_string(z) +
         "\nPolygon \"P\" [-5 -5 0  5 -5 0  5 5 0  -5 5 0]\nAttributeEnd\n";
}

// An 8 x 8 view from the centre of a sphere of radius 4 (attributes
// `sphere`) of a polygon at z = 1 filling the view (attributes `polygon`).
std::string InsideSphere(const std::string& sphere, const std::string& polygon) {
  return "Format 8 8 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" 30\nWorldBegin\nAttribute \"visibility\" \"int trace\" [1]\nAttributeBegin\n" + sphere +
         "\nSphere 4 -4 4 360\nAttributeEnd\nAttributeBegin\n" + polygon +
         "\nPolygon \"P\" [-1 -1 1  1 -1 1  1 1 1  -1 1 1]\nAttributeEnd\nWorldEnd\n";
}

TEST(Transmission, AHalfOpaqueSheetPassesHalfAndSheetsMultiply) {
  WriteShader("transmit", R"(surface transmit(float samples = 1; float cone = 0) {
    Ci = transmission(P, P + vector(0, 0, 2), "samples", samples, "samplecone", cone); Oi = 1; })");
  const std::string half = Sheet(0.5f, "Opacity [0.5 0.5 0.5]");
  Rendered r = RenderRib(GroundView("Surface \"transmit\"", half));
  ASSERT_EQ(r.error, "");
  for (int k = 0; k <= 4; ++k) EXPECT_NEAR(r.image.At(4 + k, 4)[0], 0.5, 1e-3) << k;
  // Two sheets, one coloured: per channel products.
  r = RenderRib(GroundView("Surface \"transmit\"", half + Sheet(1.0f, "Opacity [0.5 0.25 1]")));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[0], 0.25, 1e-3);
  EXPECT_NEAR(r.image.At(4, 4)[1], 0.375, 1e-3);
  EXPECT_NEAR(r.image.At(4, 4)[2], 0.0, 1e-3);
  // A sheet beyond Pdst does not count; a cone of 16 rays through the
  // (large) sheet gives the same half.
  r = RenderRib(GroundView("Surface \"transmit\" \"samples\" 16 \"cone\" 0.3", half + Sheet(2.5f, "")));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[0], 0.5, 1e-3);
}

// A point light at world (0, 0, 2) above the ground, a half-plane x > 0.3 at
// z = 1 between: the hard shadow's edge is at x = 0.6 on the ground. 101 x 3
// pixels of 0.02, centres at x = -1 + 0.02 k.
std::string ShadowScene(const std::string& lightParams) {
  return "Format 101 3 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -1.01 1.01 -0.03 0.03\nPixelSamples 1 1\n"
         "PixelFilter \"box\" 1 1\nHider \"hidden\" \"jitter\" [0]\nShadingRate 0.25\nTranslate 0 0 1\nWorldBegin\nAttribute \"visibility\" \"int trace\" [1]\n"
         "LightSource \"rtpoint\" 1 \"from\" [0 0 2] " +
         lightParams +
         "\nAttributeBegin\nSurface \"lit\"\nPolygon \"P\" [-2 -2 0  2 -2 0  2 2 0  -2 2 0]\nAttributeEnd\n"
         "AttributeBegin\nTranslate 0 0 1\nPolygon \"P\" [0.3 -5 0  5 -5 0  5 5 0  0.3 5 0]\nAttributeEnd\nWorldEnd\n";
}

TEST(RaytracedShadow, APointLightsEdgeIsWhereTheClosedFormPutsIt) {
  WriteShader("rtpoint", R"(light rtpoint(point from = point(0, 0, 0); float samples = 1; float blur = 0) {
    illuminate(from) { Cl = 1 - shadow("raytrace", Ps, "samples", samples, "blur", blur); } })");
  WriteShader("lit", R"(surface lit() { color c = 0; illuminance(P) { c += Cl; } Ci = c; Oi = 1; })");
  Rendered r = RenderRib(ShadowScene(""));
  ASSERT_EQ(r.error, "");
  int lastLit = -1, firstDark = 101;
  for (int k = 0; k < 101; ++k) {
    const float v = r.image.At(k, 1)[0];
    ASSERT_TRUE(v == 0.0f || v == 1.0f || std::abs(-1 + 0.02 * k - 0.6) < 0.02) << k << ": " << v;
    if (v == 1.0f) lastLit = std::max(lastLit, k);
    if (v == 0.0f) firstDark = std::min(firstDark, k);
  }
  // Pixel 80 is centred on the edge: 79 lit, 81 dark, nothing else in between.
  EXPECT_EQ(lastLit, 79 + (r.image.At(80, 1)[0] == 1.0f));
  EXPECT_EQ(firstDark, 81 - (r.image.At(80, 1)[0] == 0.0f));
  // A cone of half-angle 0.1 rad: half the rays from the edge's point pass
  // the half-plane's edge (symmetry); the penumbra is about 2 x 0.1 x 2 wide
  // around it on the ground, fully lit and dark beyond.
  r = RenderRib(ShadowScene("\"samples\" 256 \"blur\" 0.1"));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(80, 1)[0], 0.5, 0.03);
  EXPECT_EQ(r.image.At(60, 1)[0], 1.0f);  // x = 0.2
  EXPECT_EQ(r.image.At(100, 1)[0], 0.0f);  // x = 1.0
  for (int k = 60; k < 100; ++k) EXPECT_GE(r.image.At(k, 1)[0], r.image.At(k + 1, 1)[0] - 0.03f) << k;
}

// The standard shadowspot with PRMan's "raytrace" as its shadowname: the
// frame builds its ray scene for it, and the same edge appears.
TEST(RaytracedShadow, ShadowspotTracesWhenItsShadownameIsRaytrace) {
  WriteShader("lit", R"(surface lit() { color c = 0; illuminance(P) { c += Cl; } Ci = c; Oi = 1; })");
  std::string rib = ShadowScene("");
  rib.replace(rib.find("\"rtpoint\" 1 \"from\" [0 0 2]"), std::string("\"rtpoint\" 1 \"from\" [0 0 2]").size(),
              "\"shadowspot\" 1 \"from\" [0 0 2] \"to\" [0 0 0] \"string shadowname\" [\"raytrace\"]");
  const Rendered r = RenderRib(rib);
  ASSERT_EQ(r.error, "");
  EXPECT_GT(r.image.At(60, 1)[0], 0.1f);   // x = 0.2: lit
  EXPECT_GT(r.image.At(78, 1)[0], 0.1f);   // x = 0.56: lit
  EXPECT_EQ(r.image.At(82, 1)[0], 0.0f);   // x = 0.64: in the shadow
  EXPECT_EQ(r.image.At(90, 1)[0], 0.0f);   // x = 0.8: in the shadow, inside the cone
}

TEST(RaytracedShadow, AHalfOpaqueOccluderHalvesTheLight) {
  WriteShader("rtpoint", R"(light rtpoint(point from = point(0, 0, 0); float samples = 1; float blur = 0) {
    illuminate(from) { Cl = 1 - shadow("raytrace", Ps, "samples", samples, "blur", blur); } })");
  WriteShader("lit", R"(surface lit() { color c = 0; illuminance(P) { c += Cl; } Ci = c; Oi = 1; })");
  const Rendered r = RenderRib(GroundView("LightSource \"rtpoint\" 1 \"from\" [0 0 2]\nSurface \"lit\"",
                                          Sheet(1.0f, "Opacity [0.5 0.5 0.5]")));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[0], 0.5, 1e-3);
}

TEST(IndirectDiffuse, AUniformEnvironmentAndADiskAboveGiveTheirFormFactorMix) {
  WriteShader("indirect", R"(surface indirect(float samples = 1024) {
    Ci = indirectdiffuse(P, normal(0, 0, 1), samples, "environmentcolor", color(0.25, 0.5, 1)); Oi = 1; })");
  Rendered r = RenderRib(GroundView("Surface \"indirect\"", ""));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[0], 0.25, 1e-4);
  EXPECT_NEAR(r.image.At(4, 4)[1], 0.5, 1e-4);
  EXPECT_NEAR(r.image.At(4, 4)[2], 1.0, 1e-4);
  // A disk of colour (1, 0, 0) under "constant" 0.8 above: its form factor
  // F of the cosine-weighted hemisphere is red, the rest the environment.
  r = RenderRib(GroundView("Surface \"indirect\"",
                           "AttributeBegin\nColor [1 0 0]\nSurface \"constant\"\nTranslate 0 0 0.8\nDisk 0 1 360\nAttributeEnd"));
  ASSERT_EQ(r.error, "");
  for (int k = 0; k <= 4; ++k) {
    const double F = DiskFormFactor(1, 0.8, 2.0 * k / 9.0);
    EXPECT_NEAR(r.image.At(4 + k, 4)[0], F + 0.25 * (1 - F), 0.01) << k;
    EXPECT_NEAR(r.image.At(4 + k, 4)[2], 1 - F, 0.01) << k;
  }
}

TEST(IndirectDiffuse, AWhiteRoomGivesWhiteAndMaxdistTurnsItIntoEnvironment) {
  WriteShader("indirectroom", R"(surface indirectroom(float maxdist = 1e30) {
    Ci = indirectdiffuse(P, N, 64, "maxdist", maxdist, "environmentcolor", color(0, 0, 1)); Oi = 1; })");
  Rendered r = RenderRib(InsideSphere("Color [1 1 1]\nSurface \"constant\"",
                                      "Attribute \"visibility\" \"int trace\" [0]\nSurface \"indirectroom\""));
  ASSERT_EQ(r.error, "");
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      ASSERT_NEAR(r.image.At(x, y)[1], 1.0f, 1e-4) << x << "," << y;
    }
  // The wall is more than 4 - sqrt(3) = 2.27 away everywhere: all misses.
  r = RenderRib(InsideSphere("Color [1 1 1]\nSurface \"constant\"",
                             "Attribute \"visibility\" \"int trace\" [0]\nSurface \"indirectroom\" \"maxdist\" 2"));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(3, 3)[1], 0.0f, 1e-4);
  EXPECT_NEAR(r.image.At(3, 3)[2], 1.0f, 1e-4);
}

// One bounce: the room's own indirectdiffuse(), run at the hits, is black
// (else it would add the room's colour again: 1 instead of 0.5).
TEST(IndirectDiffuse, ShadersRunAtHitsDoNotBounceAgain) {
  WriteShader("bouncing", R"(surface bouncing() {
    Ci = Cs + indirectdiffuse(P, normalize(-P), 16, "environmentcolor", color(1, 1, 1)); Oi = 1; })");
  WriteShader("indirectroom", R"(surface indirectroom(float maxdist = 1e30) {
    Ci = indirectdiffuse(P, N, 64, "maxdist", maxdist, "environmentcolor", color(0, 0, 1)); Oi = 1; })");
  const Rendered r = RenderRib(InsideSphere("Color [0.5 0.5 0.5]\nSurface \"bouncing\"",
                                            "Attribute \"visibility\" \"int trace\" [0]\nSurface \"indirectroom\""));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(3, 3)[0], 0.5, 1e-4);
}

// A lat-long map red above the equator (t < 1/2: +z) and blue below: the
// hemisphere around world +z sees red only (the last texel row next to the
// horizon carries a negligible cosine weight).
TEST(IndirectDiffuse, MissesLookUpTheEnvironmentMapInWorldSpace) {
  Image map(64, 32, 3);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) {
      float* p = map.At(x, y);
      p[0] = y < 16 ? 1.f : 0.f, p[2] = y < 16 ? 0.f : 1.f;
    }
  const std::string path = TestDir() + "updown.tif";
  ASSERT_TRUE(WriteImage(path, map).ok());
  WriteShader("indirectenv", R"(surface indirectenv(string map = ""; float up = 1) {
    Ci = indirectdiffuse(P, normal(0, 0, up), 256, "environmentmap", map); Oi = 1; })");
  Rendered r = RenderRib(GroundView("Surface \"indirectenv\" \"string map\" \"" + path + "\"", ""));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[0], 1.0, 0.01);
  EXPECT_NEAR(r.image.At(4, 4)[2], 0.0, 0.01);
  r = RenderRib(GroundView("Surface \"indirectenv\" \"string map\" \"" + path + "\" \"up\" -1", ""));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[0], 0.0, 0.01);
  EXPECT_NEAR(r.image.At(4, 4)[2], 1.0, 0.01);
}

TEST(Trace, ReturnsTheHitSurfacesShadedColourAndBlackOnAMiss) {
  // Directions away from a point off the sphere's centre: a ray from the
  // centre runs in a meridian plane and may graze the mesh's edges there
  // exactly, which Embree (not in robust mode) may let through.
  WriteShader("tracer", R"(surface tracer() {
    Ci = trace(P, normalize(P - point(0.1, 0.03, -0.2))); Oi = 1; })");
  Rendered r = RenderRib(InsideSphere("Color [1 0.25 0]\nSurface \"constant\"",
                                      "Attribute \"visibility\" \"int trace\" [0]\nSurface \"tracer\""));
  ASSERT_EQ(r.error, "");
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      ASSERT_NEAR(r.image.At(x, y)[0], 1.0, 1e-4) << x << "," << y;
      ASSERT_NEAR(r.image.At(x, y)[1], 0.25, 1e-4) << x << "," << y;
    }
  WriteShader("tracedown", R"(surface tracedown(float dz = 1) {
    Ci = trace(P, vector(0, 0, dz), "samples", 16, "samplecone", 0.05); Oi = 1; })");
  // Up into the disk of colour (0, 1, 0.5): its colour at the centre; the
  // other way: nothing, black.
  const std::string disk = "AttributeBegin\nColor [0 1 0.5]\nSurface \"constant\"\nTranslate 0 0 0.8\nDisk 0 1 360\nAttributeEnd";
  r = RenderRib(GroundView("Surface \"tracedown\"", disk));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[1], 1.0, 1e-4);
  EXPECT_NEAR(r.image.At(4, 4)[2], 0.5, 1e-4);
  r = RenderRib(GroundView("Surface \"tracedown\" \"dz\" -1", disk));
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.image.At(4, 4)[1], 0.0f);
}

// gather's remaining options on the disk scene: any surface output
// variable, ray:origin, the two distributions (mean cosine 2/3 and 1/2),
// samplebase moving the origins within the micropolygon, a category.
TEST(Gather, SurfaceOutputsDistributionsSamplebaseAndCategories) {
  WriteShader("withoutput", R"(surface withoutput(output varying float foo = 0; output varying color bar = 0) {
    foo = 0.375; bar = color(0.125, 0.25, zcomp(P)); Ci = Cs; Oi = 1; })");
  WriteShader("gatheropts", R"(surface gatheropts(string dist = "cosine"; float base = 0) {
    float foo = 0, hits = 0, worst = 0, cosines = 0, moved = 0, n = 0;
    color bar = 0; vector d = 0; point org = 0;
    gather("illuminance", P, normal(0, 0, 1), PI / 2, 256, "surface:foo", foo, "surface:bar", bar,
           "ray:direction", d, "ray:origin", org, "distribution", dist, "samplebase", base) {
      hits += 1;
      worst = max(worst, max(abs(foo - 0.375), abs(comp(bar, 1) - 0.25)));
      worst = max(worst, abs(comp(bar, 2) - (zcomp(P) + 0.8)));
    }
    gather("", P, normal(0, 0, 1), PI / 2, 256, "ray:direction", d, "ray:origin", org,
           "distribution", dist, "samplebase", base) {
      n += 1; cosines += normalize(d) . vector(0, 0, 1); moved = max(moved, length(org - P));
    } else {
      n += 1; cosines += normalize(d) . vector(0, 0, 1); moved = max(moved, length(org - P));
    }
    Ci = color(worst, cosines / n, moved); Oi = 1; })");
  const std::string disk =
      "AttributeBegin\nSurface \"withoutput\"\nTranslate 0 0 0.8\nDisk 0 1 360\nAttributeEnd";
  Rendered r = RenderRib(GroundView("Surface \"gatheropts\"", disk));
  ASSERT_EQ(r.error, "");
  EXPECT_LT(r.image.At(4, 4)[0], 1e-3);
  EXPECT_NEAR(r.image.At(4, 4)[1], 2.0 / 3.0, 0.01);
  EXPECT_EQ(r.image.At(4, 4)[2], 0.0f);
  // Uniform in solid angle; origins within the micropolygon (at most half
  // a pixel, 1/9, per side at shading rate 0.25: |offset| < 0.0786).
  r = RenderRib(GroundView("Surface \"gatheropts\" \"dist\" \"uniform\" \"base\" 1", disk));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[1], 0.5, 0.01);
  EXPECT_GT(r.image.At(4, 4)[2], 0.0f);
  EXPECT_LT(r.image.At(4, 4)[2], 0.08f);
}

// Bad input: NaN directions, zero samples, shadow() outside illuminate:
// defined results and one warning each, however many points.
TEST(TraceBadInput, NanDirectionsAndZeroSamplesGiveDefinedResultsAndOneWarning) {
  WriteShader("tracebad", R"(surface tracebad() {
    vector nan = vector(0, 0, 0) / 0;
    color t = trace(P, nan);
    color tr = transmission(P, P + vector(0, 0, 2), "samples", 0);
    color id = indirectdiffuse(P, normal(nan), 16);
    float s = shadow("raytrace", P);
    float hits = 0;
    gather("", P, nan, PI / 2, 4) { hits += 1; }
    color env = indirectdiffuse(P, normal(0, 0, -1), 4, "environmentmap", "no-such-map.tif");
    Ci = color(comp(t, 0) + comp(id, 0) + s + hits, comp(tr, 1), comp(env, 0)); Oi = 1; })");
  Warnings w;
  ScopedErrorHandler scope(&w);
  const Rendered r = RenderRib(GroundView("Surface \"tracebad\"", Sheet(0.5f, "")));
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.image.At(4, 4)[0], 0.0f);
  EXPECT_EQ(r.image.At(4, 4)[1], 1.0f);
  EXPECT_EQ(w.Count("trace: a NaN"), 1);
  EXPECT_EQ(w.Count("transmission: 0 samples"), 1);
  EXPECT_EQ(w.Count("indirectdiffuse: a NaN"), 1);
  EXPECT_EQ(w.Count("shadow(\"raytrace\"): no light direction"), 1);
  EXPECT_EQ(w.Count("gather: a NaN"), 1);
  // A missing environment map: the fill value (0), one warning.
  EXPECT_EQ(r.image.At(4, 4)[2], 0.0f);
  EXPECT_EQ(w.Count("no-such-map.tif"), 1);
}

}  // namespace
}  // namespace shl::reyes
