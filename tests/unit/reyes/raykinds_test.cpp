// Ray kinds and what ray hits see (issue 13): `Attribute "visibility"`
// tells transmission, diffuse and specular rays apart; transmission() takes
// the hit objects' shaders' Oi; gather()'s categories; hit shading's s, t,
// u, v and derivatives from the hit primitive; `Attribute "trace" "bias"`.
#include <cmath>
#include <fstream>
#include <mutex>
#include <numbers>

#include <gtest/gtest.h>

#include "raytrace/scene.h"
#include "tests/unit/reyes/raytest.h"
#include "tests/unit/reyes/reyestest.h"
#include "util/error.h"
#include "util/imageio.h"

namespace shl::reyes {
namespace {

using raytest::Warnings;
using raytest::WriteShader;

// raytest::GroundView with a ground visible to no ray.
std::string GroundView(const std::string& surface, const std::string& above) {
  return raytest::GroundView("", surface, above);
}

// A 10 x 10 square at world height z with the given attributes, s and t
// running from 0 to 1 along x and y: s = (x + 5) / 10.
std::string Sheet(float z, const std::string& attributes) {
  return "AttributeBegin\n" + attributes + "\nTranslate 0 0 " + std::to_string(z) +
         "\nPolygon \"P\" [-5 -5 0  5 -5 0  5 5 0  -5 5 0] \"st\" [0 0  1 0  1 1  0 1]\nAttributeEnd\n";
}

const char* kTransmissionOnly = "Attribute \"visibility\" \"int transmission\" [1]";
const char* kDiffuseOnly = "Attribute \"visibility\" \"int diffuse\" [1]";
const char* kSpecularOnly = "Attribute \"visibility\" \"int specular\" [1]";

// The red channel at ground pixel (4 + k, 4) of rib.
float Red(const std::string& rib, int k = 0) {
  const Rendered r = RenderRib(rib);
  EXPECT_EQ(r.error, "");
  return r.error.empty() ? r.image.At(4 + k, 4)[0] : -1.0f;
}

void WriteKindShaders() {
  // The light that passes to 2 above the ground, the colour straight up,
  // and the occluded fraction of the upper hemisphere.
  WriteShader("kindtransmit", R"(surface kindtransmit() {
    Ci = transmission(P, P + vector(0, 0, 2)); Oi = 1; })");
  WriteShader("kindtrace", R"(surface kindtrace() { Ci = trace(P, vector(0, 0, 1)); Oi = 1; })");
  WriteShader("kindoccl", R"(surface kindoccl() {
    float o = occlusion(P, normal(0, 0, 1), 64); Ci = color(o, o, o); Oi = 1; })");
}

// raytrace/'s side: a geometry's mask against the ray's, and the hit's
// barycentric coordinates.
TEST(RayKinds, GeometryMasksAndBarycentricsInTheRayScene) {
  TriangleMesh tri;
  tri.positions = {Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 1)};
  tri.indices = {0, 1, 2};
  Scene scene;
  ASSERT_TRUE(scene.AddMesh(tri, "triangle", 0x1u));
  ASSERT_TRUE(scene.Commit().ok());
  // Through (0.25, 0.5): (1 - u - v) v0 + u v1 + v v2 with u = 0.25, v = 0.5.
  const std::vector<Ray> rays(1, Ray(Vec3(0.25f, 0.5f, 0), Vec3(0, 0, 1), 0, 10));
  std::vector<Hit> hits(1);
  scene.Intersect(rays, hits, 0x1u);
  ASSERT_TRUE(hits[0].Valid());
  EXPECT_NEAR(hits[0].t, 1.0f, 1e-6f);
  EXPECT_NEAR(hits[0].u, 0.25f, 1e-6f);
  EXPECT_NEAR(hits[0].v, 0.5f, 1e-6f);
  scene.Intersect(rays, hits, 0x6u);
  EXPECT_FALSE(hits[0].Valid());
  Ray blocked = rays[0], passing = rays[0];
  passing.mask = 0x2u;
  EXPECT_TRUE(scene.Occluded(blocked));
  EXPECT_FALSE(scene.Occluded(passing));
}

TEST(RayKinds, EachTracingFunctionSeesOnlyObjectsVisibleToItsKind) {
  WriteKindShaders();
  const std::string red = "Color [1 0 0]\nOpacity [0.5 0.5 0.5]\nSurface \"constant\"";
  const auto sheet = [&](const char* visibility) { return Sheet(0.5f, std::string(visibility) + "\n" + red); };
  // transmission(): a half-opaque transmission-only sheet passes half; a
  // sheet visible to other kinds only passes all.
  EXPECT_NEAR(Red(GroundView("Surface \"kindtransmit\"", sheet(kTransmissionOnly))), 0.5, 1e-3);
  EXPECT_NEAR(Red(GroundView("Surface \"kindtransmit\"", sheet(kDiffuseOnly))), 1.0, 1e-6);
  EXPECT_NEAR(Red(GroundView("Surface \"kindtransmit\"", sheet(kSpecularOnly))), 1.0, 1e-6);
  // trace(): the sheet's colour (constant: Ci = Cs Os... its Ci) only when specular.
  const float traced = Red(GroundView("Surface \"kindtrace\"", sheet(kSpecularOnly)));
  EXPECT_GT(traced, 0.4f);
  EXPECT_EQ(Red(GroundView("Surface \"kindtrace\"", sheet(kTransmissionOnly))), 0.0f);
  EXPECT_EQ(Red(GroundView("Surface \"kindtrace\"", sheet(kDiffuseOnly))), 0.0f);
  // occlusion(): only diffuse. Under a 10 x 10 sheet 0.5 up nearly every
  // ray of the hemisphere is blocked (a disk of radius 5: 0.99).
  EXPECT_GT(Red(GroundView("Surface \"kindoccl\"", sheet(kDiffuseOnly))), 0.95f);
  EXPECT_EQ(Red(GroundView("Surface \"kindoccl\"", sheet(kTransmissionOnly))), 0.0f);
  EXPECT_EQ(Red(GroundView("Surface \"kindoccl\"", sheet(kSpecularOnly))), 0.0f);
  // PRMan 11's "int trace" is every kind the others do not name.
  const char* trace = "Attribute \"visibility\" \"int trace\" [1]";
  const char* traceNoShadow = "Attribute \"visibility\" \"int trace\" [1] \"int transmission\" [0]";
  EXPECT_NEAR(Red(GroundView("Surface \"kindtransmit\"", sheet(trace))), 0.5, 1e-3);
  EXPECT_GT(Red(GroundView("Surface \"kindoccl\"", sheet(trace))), 0.95f);
  EXPECT_NEAR(Red(GroundView("Surface \"kindtrace\"", sheet(trace))), traced, 1e-6);
  EXPECT_NEAR(Red(GroundView("Surface \"kindtransmit\"", sheet(traceNoShadow))), 1.0, 1e-6);
  EXPECT_NEAR(Red(GroundView("Surface \"kindtrace\"", sheet(traceNoShadow))), traced, 1e-6);
  // PRMan 12's "string transmission": "transparent" casts no shadow.
  EXPECT_NEAR(Red(GroundView("Surface \"kindtransmit\"",
                             sheet("Attribute \"visibility\" \"string transmission\" [\"transparent\"]"))),
              1.0, 1e-6);
}

TEST(RayKinds, ATransmissionOnlyOccluderShadowsALightButIsNotReflected) {
  WriteKindShaders();
  // A distant light straight down through a sheet with ray-traced shadows.
  WriteShader("kindsun", R"(light kindsun(string shadowname = "raytrace") {
    solar(vector(0, 0, -1), 0) { Cl = 1 - shadow(shadowname, Ps, "maxdist", 10); } })");
  WriteShader("kindlit", R"(surface kindlit() {
    color c = 0; illuminance(P) { c += Cl; } Ci = c + trace(P, vector(0, 0, 1)); Oi = 1; })");
  const std::string opaque = Sheet(0.5f, std::string(kTransmissionOnly) + "\nColor [0 1 0]\nSurface \"constant\"");
  const std::string rib = GroundView("LightSource \"kindsun\" 1\nSurface \"kindlit\"", opaque);
  const Rendered r = RenderRib(rib);
  ASSERT_EQ(r.error, "");
  // Shadowed (no light), and the sheet's green is not seen by trace().
  for (int k = 0; k <= 4; ++k) {
    EXPECT_NEAR(r.image.At(4 + k, 4)[0], 0.0, 1e-6) << k;
    EXPECT_NEAR(r.image.At(4 + k, 4)[1], 0.0, 1e-6) << k;
  }
}

TEST(Transmission, TakesTheHitShadersOpacity) {
  WriteKindShaders();
  // Oi = 0.5 from the shader, whatever the Opacity attribute says; then Oi
  // = s, which runs from 0 to 1 across the sheet: at x, 1 - (x + 5) / 10.
  WriteShader("halfoi", R"(surface halfoi() { Oi = 0.5; Ci = Oi * Cs; })");
  WriteShader("soi", R"(surface soi() { Oi = s; Ci = Oi * Cs; })");
  const std::string vis = std::string(kTransmissionOnly) + "\nOpacity [1 1 1]\n";
  EXPECT_NEAR(Red(GroundView("Surface \"kindtransmit\"", Sheet(0.5f, vis + "Surface \"halfoi\""))), 0.5, 1e-3);
  // "primitive" hits take the Opacity attribute (opaque here); PRMan 12's
  // "Os" the same; "opaque" blocks even a transparent shader.
  EXPECT_NEAR(Red(GroundView("Surface \"kindtransmit\"",
                             Sheet(0.5f, vis + "Attribute \"shade\" \"string transmissionhitmode\" [\"primitive\"]\n"
                                               "Surface \"halfoi\""))),
              0.0, 1e-6);
  EXPECT_NEAR(Red(GroundView("Surface \"kindtransmit\"",
                             Sheet(0.5f, "Attribute \"visibility\" \"string transmission\" [\"Os\"]\n"
                                         "Opacity [0.25 0.25 0.25]\nSurface \"halfoi\""))),
              0.75, 1e-3);
  EXPECT_NEAR(Red(GroundView("Surface \"kindtransmit\"",
                             Sheet(0.5f, "Attribute \"visibility\" \"string transmission\" [\"opaque\"]\n"
                                         "Opacity [0.25 0.25 0.25]\nSurface \"halfoi\""))),
              0.0, 1e-6);
  const Rendered r = RenderRib(GroundView("Surface \"kindtransmit\"", Sheet(0.5f, vis + "Surface \"soi\"")));
  ASSERT_EQ(r.error, "");
  for (int k = 0; k <= 4; ++k) EXPECT_NEAR(r.image.At(4 + k, 4)[0], 1 - (2.0 * k / 9 + 5) / 10, 2e-3) << k;
}

TEST(HitShading, SeesTheHitPrimitivesParameters) {
  // trace() straight up returns the sheet's s, t and its derivatives'
  // lengths over 10 (1: the sheet is 10 units across in u and in v).
  WriteShader("kindtrace", R"(surface kindtrace() { Ci = trace(P, vector(0, 0, 1)); Oi = 1; })");
  WriteShader("stcolor", R"(surface stcolor() { Ci = color(s, t, 0); Oi = 1; })");
  WriteShader("dcolor", R"(surface dcolor() { Ci = color(length(dPdu), length(dPdv), u + v) / 10; Oi = 1; })");
  Rendered r = RenderRib(GroundView("Surface \"kindtrace\"", Sheet(0.5f, std::string(kSpecularOnly) + "\nSurface \"stcolor\"")));
  ASSERT_EQ(r.error, "");
  for (int k = 0; k <= 4; ++k) {
    EXPECT_NEAR(r.image.At(4 + k, 4)[0], (2.0 * k / 9 + 5) / 10, 1e-3) << k;
    EXPECT_NEAR(r.image.At(4 + k, 4)[1], 0.5, 1e-3) << k;
  }
  // Pixel (4, 4 - m) sees y = 2m/9 (raster y runs down).
  for (int m = 1; m <= 4; ++m) EXPECT_NEAR(r.image.At(4, 4 - m)[1], (2.0 * m / 9 + 5) / 10, 1e-3) << m;
  r = RenderRib(GroundView("Surface \"kindtrace\"", Sheet(0.5f, std::string(kSpecularOnly) + "\nSurface \"dcolor\"")));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[0], 1.0, 1e-3);
  EXPECT_NEAR(r.image.At(4, 4)[1], 1.0, 1e-3);
  // u + v at the sheet's centre: 1 whichever corner is (0, 0).
  EXPECT_NEAR(r.image.At(4, 4)[2], 0.1, 1e-3);
}

// The ray scene is built in camera space turned to the world's axes
// (tracespace.h): under a camera tilted by 20 degrees and turned by 30,
// transmission rays still see only transmission objects and take their
// shaders' Oi, and a hit seen by a ray straight up in world space has the
// sheet's s, t and derivative lengths. The centre pixel sees the origin.
TEST(RayKinds, ATiltedCameraTracesTheSameKindsAndParameters) {
  WriteKindShaders();
  const auto tilted = [](std::string rib) {
    const std::string camera = "Translate 0 0 1\n";
    rib.replace(rib.find(camera), camera.size(), camera + "Rotate 20 1 0 0\nRotate 30 0 0 1\n");
    return rib;
  };
  WriteShader("halfoi", R"(surface halfoi() { Oi = 0.5; Ci = Oi * Cs; })");
  const std::string vis = std::string(kTransmissionOnly) + "\nOpacity [1 1 1]\n";
  EXPECT_NEAR(Red(tilted(GroundView("Surface \"kindtransmit\"", Sheet(0.5f, vis + "Surface \"halfoi\"")))), 0.5, 1e-3);
  // A specular-only sheet is not in the transmission rays' way.
  EXPECT_NEAR(Red(tilted(GroundView("Surface \"kindtransmit\"",
                                    Sheet(0.5f, std::string(kSpecularOnly) + "\nSurface \"halfoi\"")))),
              1.0, 1e-3);
  WriteShader("worldup", R"(surface worldup() { Ci = trace(P, vector "world" (0, 0, 1)); Oi = 1; })");
  WriteShader("stdcolor", R"(surface stdcolor() { Ci = color(s, t, length(dPdu) / 10); Oi = 1; })");
  const Rendered r =
      RenderRib(tilted(GroundView("Surface \"worldup\"", Sheet(0.5f, std::string(kSpecularOnly) + "\nSurface \"stdcolor\""))));
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[0], 0.5, 2e-3);
  EXPECT_NEAR(r.image.At(4, 4)[1], 0.5, 2e-3);
  EXPECT_NEAR(r.image.At(4, 4)[2], 1.0, 2e-3);
}

TEST(HitShading, ADisplacedTracedSurfaceKeepsItsParameters) {
  // The sheet lifted by its displacement shader and traced displaced
  // (`Attribute "trace" "displacements"`): its s where the rays meet it,
  // 0.2 higher (camera z 1.7, not 1.5).
  WriteShader("kindtrace", R"(surface kindtrace() { Ci = trace(P, vector(0, 0, 1)); Oi = 1; })");
  WriteShader("szcolor", R"(surface szcolor() { Ci = color(s, zcomp(P), 0); Oi = 1; })");
  WriteShader("kindlift", R"(displacement kindlift() { P += vector(0, 0, 0.2); N = calculatenormal(P); })");
  const Rendered r = RenderRib(GroundView(
      "Surface \"kindtrace\"",
      Sheet(0.5f, std::string(kSpecularOnly) + "\nAttribute \"trace\" \"int displacements\" [1]\n"
                  "Attribute \"displacementbound\" \"sphere\" [0.2]\nDisplacement \"kindlift\"\nSurface \"szcolor\"")));
  ASSERT_EQ(r.error, "");
  for (int k = 0; k <= 4; ++k) {
    EXPECT_NEAR(r.image.At(4 + k, 4)[0], (2.0 * k / 9 + 5) / 10, 1e-3) << k;
    EXPECT_NEAR(r.image.At(4 + k, 4)[1], 1.7, 1e-3) << k;
  }
}

TEST(HitShading, AnInstanceHitHasItsPrototypesParametersInItsOwnPlace) {
  // The sheet as an object instanced twice scaled by 2 in x and y (an
  // Embree instance of one prototype): s = (x / 2 + 5) / 10 under it, and
  // the derivatives twice as long (20 units across).
  WriteShader("kindtrace", R"(surface kindtrace() { Ci = trace(P, vector(0, 0, 1)); Oi = 1; })");
  WriteShader("stdcolor", R"(surface stdcolor() { Ci = color(s, length(dPdu) / 20, length(dPdv) / 20); Oi = 1; })");
  const std::string object = "ObjectBegin 1\nPolygon \"P\" [-5 -5 0  5 -5 0  5 5 0  -5 5 0] \"st\" [0 0  1 0  1 1  0 1]\n"
                             "ObjectEnd\n";
  const std::string instances = "AttributeBegin\n" + std::string(kSpecularOnly) + "\nSurface \"stdcolor\"\n" + object +
                                "AttributeBegin\nTranslate 0 0 0.5\nScale 2 2 1\nObjectInstance 1\nAttributeEnd\n"
                                "AttributeBegin\nTranslate 0 0 3\nScale 2 2 1\nObjectInstance 1\nAttributeEnd\nAttributeEnd\n";
  FrameReport report;
  const Rendered r = RenderRib(GroundView("Surface \"kindtrace\"", instances), 0, nullptr, &report);
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(report.stats.rayInstances, 2);
  for (int k = 0; k <= 4; ++k) {
    EXPECT_NEAR(r.image.At(4 + k, 4)[0], (k / 9.0 + 5) / 10, 1e-3) << k;
    EXPECT_NEAR(r.image.At(4 + k, 4)[1], 1.0, 1e-3) << k;
    EXPECT_NEAR(r.image.At(4 + k, 4)[2], 1.0, 1e-3) << k;
  }
}

TEST(HitShading, ATexturedHitReturnsItsTextureAtTheHitsST) {
  // A ramp texture whose red is its s: trace() from the ground up reads it
  // at the sheet's s = (x + 5) / 10.
  Image ramp(64, 4, 3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 64; ++x) ramp.At(x, y)[0] = (x + 0.5f) / 64, ramp.At(x, y)[1] = 0.25f;
  const std::string path = TestDir() + "ramp.tif";
  ASSERT_TRUE(WriteImage(path, ramp).ok());
  WriteShader("kindtrace", R"(surface kindtrace() { Ci = trace(P, vector(0, 0, 1)); Oi = 1; })");
  WriteShader("textured", R"(surface textured(string map = "") { Ci = color texture(map, s, t); Oi = 1; })");
  const Rendered r = RenderRib(GroundView(
      "Surface \"kindtrace\"",
      Sheet(0.5f, std::string(kSpecularOnly) + "\nSurface \"textured\" \"string map\" \"" + path + "\"")));
  ASSERT_EQ(r.error, "");
  for (int k = 0; k <= 4; ++k) {
    EXPECT_NEAR(r.image.At(4 + k, 4)[0], (2.0 * k / 9 + 5) / 10, 0.02) << k;
    EXPECT_NEAR(r.image.At(4 + k, 4)[1], 0.25, 1e-3) << k;
  }
}

TEST(HitShading, AQuadricHitHasItsOwnV) {
  // Rays straight up from the ground meet a sphere of radius 4 round the
  // ground's centre at height sqrt(16 - x^2); the sphere's v there is
  // (asin(z / 4) + pi/2) / pi. Turned so that its seam (a plane of mesh
  // edges the vertical rays would run in) is off the rays' row; the ray
  // through the pole (a vertex of many triangles) is left out.
  WriteShader("kindtrace", R"(surface kindtrace() { Ci = trace(P, vector(0, 0, 1)); Oi = 1; })");
  WriteShader("vcolor", R"(surface vcolor() { Ci = color(v, u, 1); Oi = 1; })");
  const Rendered r = RenderRib(GroundView("Surface \"kindtrace\"", "AttributeBegin\n" + std::string(kSpecularOnly) +
                                                                       "\nSurface \"vcolor\"\nRotate 7 0 0 1\nSphere 4 -4 4 360\nAttributeEnd\n"));
  ASSERT_EQ(r.error, "");
  for (int k = 1; k <= 4; ++k) {
    const double x = 2.0 * k / 9, z = std::sqrt(16 - x * x);
    EXPECT_NEAR(r.image.At(4 + k, 4)[0], (std::asin(z / 4) + std::numbers::pi / 2) / std::numbers::pi, 2e-3) << k;
  }
}

TEST(Gather, CategoriesChooseWhatTheSamplesSee) {
  // Hits and misses of 16 rays up under an opaque diffuse sheet.
  WriteShader("kindgather", R"(surface kindgather(string category = "illuminance") {
    float hits = 0, misses = 0;
    vector d = 0;
    gather(category, P, vector(0, 0, 1), 0.5, 16, "ray:direction", d) { hits += 1; } else { misses += zcomp(d) > 0; }
    Ci = color(hits, misses, 0) / 16; Oi = 1; })");
  const std::string sheet = Sheet(0.5f, kDiffuseOnly);
  const auto render = [&](const std::string& category) {
    return RenderRib(GroundView("Surface \"kindgather\" \"string category\" \"" + category + "\"", sheet));
  };
  Rendered r = render("illuminance");
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[0], 1.0, 1e-6);
  EXPECT_NEAR(r.image.At(4, 4)[1], 0.0, 1e-6);
  // "samplepattern" traces nothing: every sample is a miss with its direction.
  r = render("samplepattern");
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[0], 0.0, 1e-6);
  EXPECT_NEAR(r.image.At(4, 4)[1], 1.0, 1e-6);
  // An unknown category: one warning, traced as "illuminance".
  Warnings warnings;
  {
    ScopedErrorHandler scope(&warnings);
    r = render("nosuchcategory");
  }
  ASSERT_EQ(r.error, "");
  EXPECT_NEAR(r.image.At(4, 4)[0], 1.0, 1e-6);
  EXPECT_EQ(warnings.Count("unknown category"), 1);
}

TEST(Gather, TheEnvironmentCategoryReadsTheMapInEachSamplesDirection) {
  // A lat-long map red above the equator (+z) and blue below; gather's 64
  // samples in the cone of 0.5 rad round +z, then round -z, all reach it
  // (the sheet above is not traced).
  Image map(64, 32, 3);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) map.At(x, y)[0] = y < 16 ? 1.f : 0.f, map.At(x, y)[2] = y < 16 ? 0.f : 1.f;
  const std::string path = TestDir() + "kindupdown.tif";
  ASSERT_TRUE(WriteImage(path, map).ok());
  WriteShader("kindenv", R"(surface kindenv(string map = ""; float up = 1) {
    color sum = 0, c = 0;
    float n = 0;
    gather("environment", P, vector(0, 0, up), 0.5, 64, "environmentmap", map, "environment:color", c) {
      sum += c; n += 1;
    }
    Ci = sum / 64; Oi = n / 64; })");
  for (float up : {1.0f, -1.0f}) {
    const Rendered r = RenderRib(GroundView("Surface \"kindenv\" \"string map\" \"" + path + "\" \"up\" " +
                                                std::to_string(up),
                                            Sheet(0.5f, kDiffuseOnly)));
    ASSERT_EQ(r.error, "");
    EXPECT_NEAR(r.image.At(4, 4)[0], up > 0 ? 1.0 : 0.0, 0.01) << up;
    EXPECT_NEAR(r.image.At(4, 4)[2], up > 0 ? 0.0 : 1.0, 0.01) << up;
    EXPECT_NEAR(r.image.At(4, 4)[3], 1.0, 1e-6) << up;  // every sample ran the hit branch
  }
}

TEST(TraceBias, TheObjectsBiasAttributeStartsItsRaysFurtherOut) {
  WriteKindShaders();
  // A half-opaque sheet 0.3 above the ground: rays that start 0.5 out pass it.
  const std::string sheet = Sheet(0.3f, std::string(kTransmissionOnly) + "\nOpacity [0.5 0.5 0.5]");
  EXPECT_NEAR(Red(GroundView("Surface \"kindtransmit\"", sheet)), 0.5, 1e-3);
  EXPECT_NEAR(Red(GroundView("Attribute \"trace\" \"float bias\" [0.5]\nSurface \"kindtransmit\"", sheet)), 1.0, 1e-6);
  EXPECT_NEAR(Red(GroundView("Attribute \"trace\" \"float bias\" [0.2]\nSurface \"kindtransmit\"", sheet)), 0.5, 1e-3);
}

}  // namespace
}  // namespace shl::reyes
