// Procedurals run lazily, when their bound first reaches a bucket
// (renderer/reyes/procedural.h), and DSO procedurals (Procedural
// "DynamicLoad") calling Ri* functions into the renderer.
#include <dlfcn.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "renderer/reyes/subdiv.h"
#include "tests/unit/reyes/reyestest.h"
#include "tests/unit/sl/services_testutil.h"

namespace shl::reyes {
namespace {

using sl::testing::Recorder;

// Keeps each diagnostic whole: "file:line:col: warning: message".
struct LocatedRecorder : ErrorHandler {
  std::vector<std::string> messages;
  void Report(const Diagnostic& d) override { messages.push_back(d.ToString()); }
};

// Orthographic 64x64 view of [-2,2]^2 (a pixel is 1/16 unit, 256 pixels a
// square unit), eye at z = 0, 16x16 buckets.
std::string Ortho64() {
  return "Format 64 64 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -2 2 -2 2\n"
         "PixelSamples 2 2\nPixelFilter \"box\" 1 1\n";
}

// A RunProgram procedural that appends a line to NAME.ran each time it
// runs (its data is "NAME RADIUS") and answers with a disk of RADIUS.
void WriteMarkingProgram() {
  std::ofstream(TestDir() + "mark.sh") << "read detail name radius\necho ran >> \"$name.ran\"\n"
                                          "echo \"Disk 0 $radius 360\"\nprintf '\\377'\n";
}

int Runs(const std::string& name) {
  std::ifstream in(TestDir() + name + ".ran");
  int lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  return lines;
}

void ForgetRuns(std::initializer_list<const char*> names) {
  for (const char* n : names) std::filesystem::remove(TestDir() + n + ".ran");
}

TEST(LazyProcedural, OnlyAProceduralWhoseBoundReachesABucketRunsAndItRunsOnce) {
  WriteMarkingProgram();
  ForgetRuns({"wide", "off"});
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  // "wide" reaches all 16 buckets, "off" none (it lies beyond the right edge).
  Rendered r = RenderRib(Ortho64() + "WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n"
                         "Procedural \"RunProgram\" [\"sh mark.sh\" \"wide 1.5\"] [-1.9 1.9 -1.9 1.9 0 0]\n"
                         "Translate 10 0 0\n"
                         "Procedural \"RunProgram\" [\"sh mark.sh\" \"off 1\"] [-1 1 -1 1 0 0]\n"
                         "WorldEnd\n",
                         2);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(rec.messages.empty()) << rec.messages[0];
  EXPECT_EQ(Runs("wide"), 1);
  EXPECT_EQ(Runs("off"), 0);
  EXPECT_NEAR(Sum(r.image, 3), kPi * 1.5 * 1.5 * 256, kPi * 1.5 * 1.5 * 256 * 0.01);
}

TEST(LazyProcedural, NestedProceduralsRunInTheStateOfTheirOwnRequest) {
  WriteMarkingProgram();
  ForgetRuns({"nested-off"});
  const std::string dir = TestDir();
  // The outer archive moves right and turns green, then asks for the inner
  // one (a disk) there, and for a program far off screen.
  std::ofstream(dir + "outer.rib") << "Color [0 1 0]\nTranslate 1 0 0\n"
                                      "Procedural \"DelayedReadArchive\" [\"inner.rib\"] [-0.5 0.5 -0.5 0.5 0 0]\n"
                                      "Procedural \"RunProgram\" [\"sh mark.sh\" \"nested-off 1\"] [9 10 9 10 0 0]\n";
  std::ofstream(dir + "inner.rib") << "Disk 0 0.5 360\n";
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  Rendered r = RenderRib(Ortho64() + "WorldBegin\nSurface \"constant\"\nColor [1 0 0]\nTranslate 0 0 5\n"
                         "Procedural \"DelayedReadArchive\" [\"" + dir + "outer.rib\"] [-2 2 -2 2 0 0]\n"
                         "Color [0 0 1]\nTranslate -1 0 0\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(rec.messages.empty()) << rec.messages[0];
  EXPECT_NEAR(Sum(r.image, 1), kPi * 0.25 * 256, kPi * 0.25 * 256 * 0.02);  // green, radius 0.5
  EXPECT_EQ(Sum(r.image, 0), 0);  // neither the colour before the request
  EXPECT_EQ(Sum(r.image, 2), 0);  // nor the one after it
  EXPECT_NEAR(r.image.At(48, 32)[1], 1, 1e-6);  // centred at x = 1
  EXPECT_EQ(Runs("nested-off"), 0);
}

TEST(LazyProcedural, ImagesAreTheSameForAnyNumberOfThreads) {
  WriteMarkingProgram();
  std::string rib = Ortho64() + "WorldBegin\nSurface \"matte\"\nLightSource \"distantlight\" 1\nTranslate 0 0 5\n";
  for (int k = 0; k < 16; ++k) {
    const double x = -1.5 + (k % 4), y = -1.5 + (k / 4), radius = 0.3 + 0.04 * k;
    rib += "AttributeBegin\nTranslate " + std::to_string(x) + " " + std::to_string(y) +
           " 0\nProcedural \"RunProgram\" [\"sh mark.sh\" \"threads " + std::to_string(radius) +
           "\"] [-0.5 0.5 -0.5 0.5 -0.5 0.5]\nAttributeEnd\n";
  }
  rib += "WorldEnd\n";
  Rendered one = RenderRib(rib, 1), two = RenderRib(rib, 2);
  ASSERT_TRUE(one.error.empty()) << one.error;
  ASSERT_TRUE(two.error.empty()) << two.error;
  ASSERT_EQ(one.image.pixels.size(), two.image.pixels.size());
  EXPECT_EQ(one.image.pixels, two.image.pixels);
  EXPECT_GT(Sum(one.image, 3), 16 * kPi * 0.09 * 256 * 0.99);
}

TEST(LazyProcedural, RequestsThatChangeTheFrameAreRefusedWhileItRenders) {
  std::ofstream(TestDir() + "lights.rib") << "LightSource \"pointlight\" 7\nFormat 8 8 1\nDisk 0 1 360\n";
  LocatedRecorder rec;
  ScopedErrorHandler scope(&rec);
  Rendered r = RenderRib(Ortho64() + "WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n"
                         "Procedural \"DelayedReadArchive\" [\"" + TestDir() + "lights.rib\"] [-1 1 -1 1 0 0]\n"
                         "WorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(rec.messages.size(), 2u) << (rec.messages.empty() ? "" : rec.messages[0]);
  EXPECT_NE(rec.messages[0].find("lights.rib:1:1: warning: "), std::string::npos) << rec.messages[0];
  EXPECT_NE(rec.messages[0].find("LightSource: inside a procedural run while the frame renders, ignored"),
            std::string::npos) << rec.messages[0];
  EXPECT_NE(rec.messages[1].find("lights.rib:2:1: warning: Format: inside a procedural"), std::string::npos) << rec.messages[1];
  EXPECT_EQ(r.image.width, 64);
  EXPECT_NEAR(Sum(r.image, 3), kPi * 256, kPi * 256 * 0.01);
}

TEST(LazyProcedural, AFrameThatTracesRaysRunsEveryProceduralFirstAndItsGeometryOccludes) {
  WriteMarkingProgram();
  ForgetRuns({"traced-off"});
  std::ofstream(TestDir() + "occl.sl") << "surface occl() { Ci = occlusion(P, normal(0, 0, -1), 256); Oi = 1; }\n";
  std::ofstream(TestDir() + "occluder.rib") << "Surface \"constant\"\nDisk 0 0.7 360\n";
  // The ground faces the camera; a disk hangs between them, written
  // directly or read by a procedural: rays see the same scene.
  const std::string head = Ortho64() + "WorldBegin\nTranslate 0 0 5\nSurface \"occl\"\n"
                           "Polygon \"P\" [-2 -2 0  2 -2 0  2 2 0  -2 2 0]\nTranslate 0 0 -0.5\n";
  Rendered direct = RenderRib(head + "Surface \"constant\"\nDisk 0 0.7 360\nWorldEnd\n");
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  Rendered lazy = RenderRib(head + "Procedural \"DelayedReadArchive\" [\"" + TestDir() +
                            "occluder.rib\"] [-1 1 -1 1 0 0]\nTranslate 20 0 0\n"
                            "Procedural \"RunProgram\" [\"sh mark.sh\" \"traced-off 1\"] [-1 1 -1 1 0 0]\n"
                            "WorldEnd\n");
  ASSERT_TRUE(direct.error.empty()) << direct.error;
  ASSERT_TRUE(lazy.error.empty()) << lazy.error;
  EXPECT_TRUE(rec.messages.empty()) << rec.messages[0];
  EXPECT_EQ(Runs("traced-off"), 1);  // run although off screen: a ray might have reached it
  EXPECT_LT(direct.image.At(44, 32)[0], 0.9f);  // the ground beside the disk is occluded
  EXPECT_EQ(direct.image.pixels, lazy.image.pixels);
}

TEST(LazyProcedural, WhatItMakesMovesWithTheTransformMotionOfTheRequest) {
  std::ofstream(TestDir() + "square.rib") << "Polygon \"P\" [-0.5 -0.5 0  0.5 -0.5 0  0.5 0.5 0  -0.5 0.5 0]\n";
  // The square moves one unit right over the shutter: as a procedural it
  // blurs exactly as when written directly.
  const std::string head = Ortho64() + "Shutter 0 1\nWorldBegin\nSurface \"constant\"\nTranslate -0.5 0 5\n"
                           "MotionBegin [0 1]\nTranslate 0 0 0\nTranslate 1 0 0\nMotionEnd\n";
  Rendered direct = RenderRib(head + "Polygon \"P\" [-0.5 -0.5 0  0.5 -0.5 0  0.5 0.5 0  -0.5 0.5 0]\nWorldEnd\n");
  Rendered lazy = RenderRib(head + "Procedural \"DelayedReadArchive\" [\"" + TestDir() +
                            "square.rib\"] [-0.5 0.5 -0.5 0.5 0 0]\nWorldEnd\n");
  ASSERT_TRUE(direct.error.empty()) << direct.error;
  ASSERT_TRUE(lazy.error.empty()) << lazy.error;
  EXPECT_NEAR(Sum(direct.image, 3), 256, 256 * 0.02);  // a unit square's coverage, smeared
  EXPECT_GT(direct.image.At(44, 32)[3], 0.f);           // reaches x = 0.75, beyond the square at time 0
  EXPECT_LT(direct.image.At(44, 32)[3], 1.f);
  EXPECT_EQ(direct.image.pixels, lazy.image.pixels);
}

// The test DSO (lazyproc_dso.cpp), loaded here too so that its counters
// survive the renderer's dlclose.
struct TestDso {
  void* handle = ::dlopen(SHL_LAZYPROC_DSO, RTLD_NOW);
  int Live() const { return reinterpret_cast<int (*)()>(::dlsym(handle, "LazyprocLiveData"))(); }
  int Subdivisions() const { return reinterpret_cast<int (*)()>(::dlsym(handle, "LazyprocSubdivisions"))(); }
  ~TestDso() {
    if (handle) ::dlclose(handle);
  }
};

std::string DsoSearchPath() {
  return "Option \"searchpath\" \"procedural\" [\"" + std::filesystem::path(SHL_LAZYPROC_DSO).parent_path().string() +
         "\"]\n";
}

TEST(DsoProcedural, ItsRiCallsAndItsOwnProceduralsRenderInTheAttributesOfTheRequest) {
  TestDso dso;
  ASSERT_TRUE(dso.handle) << ::dlerror();
  const int before = dso.Subdivisions();
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  // Two levels of quarters: 1 + 4 + 16 subdivisions, 16 squares tiling [-1,1]^2.
  Rendered r = RenderRib(Ortho64() + DsoSearchPath() + "WorldBegin\nSurface \"constant\"\nColor [0 1 0]\n"
                         "Translate 0 0 5\nProcedural \"DynamicLoad\" [\"lazyproc_dso\" \"2 1\"] [-1 1 -1 1 0 0]\n"
                         "Color [1 0 0]\nWorldEnd\n",
                         2);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(rec.messages.empty()) << rec.messages[0];
  EXPECT_NEAR(Sum(r.image, 3), 4 * 256, 1e-3);
  EXPECT_NEAR(Sum(r.image, 1), 4 * 256, 1e-3);
  EXPECT_EQ(Sum(r.image, 0), 0);
  EXPECT_EQ(dso.Subdivisions() - before, 21);
  EXPECT_EQ(dso.Live(), 0);  // every data block freed
}

TEST(DsoProcedural, PartsOffScreenAreNeverSubdividedAndTheirDataIsFreed) {
  TestDso dso;
  ASSERT_TRUE(dso.handle) << ::dlerror();
  const int before = dso.Subdivisions();
  // The square [1.5, 5.5]^2: of its quarters only [1.5, 3.5]^2 reaches the
  // screen ([-2, 2]^2), and of that one's only [1.5, 2.5]^2; the second
  // procedural lies wholly off screen.
  Rendered r = RenderRib(Ortho64() + DsoSearchPath() + "WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n"
                         "AttributeBegin\nTranslate 3.5 3.5 0\n"
                         "Procedural \"DynamicLoad\" [\"lazyproc_dso\" \"2 2\"] [-2 2 -2 2 0 0]\nAttributeEnd\n"
                         "Translate -10 0 0\nProcedural \"DynamicLoad\" [\"lazyproc_dso\" \"3 1\"] [-1 1 -1 1 0 0]\n"
                         "WorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(dso.Subdivisions() - before, 3);
  EXPECT_EQ(dso.Live(), 0);
  EXPECT_NEAR(Sum(r.image, 3), 0.25 * 256, 1e-3);  // [1.5, 2]^2 of the screen
}

TEST(DsoProcedural, AMissingDsoIsOneWarningNamingIt) {
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  Rendered r = RenderRib(Ortho64() + "WorldBegin\nProcedural \"DynamicLoad\" [\"no-such-dso\" \"\"] [-1 1 -1 1 0 0]\n"
                         "WorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(rec.messages.size(), 1u);
  EXPECT_NE(rec.messages[0].find("DSO \"no-such-dso\" not found on the procedural search path"), std::string::npos)
      << rec.messages[0];
}

// SubdivisionMesh "loop" -------------------------------------------------------

// The regular tetrahedron with corners v (|v|^2 = 3, v.w = -1 for two
// corners), faces wound outwards.
const char* kTetrahedron =
    "SubdivisionMesh \"loop\" [3 3 3 3] [0 1 2  0 3 1  0 2 3  1 3 2] [] [] [] []\n"
    "  \"P\" [1 1 1  1 -1 -1  -1 1 -1  -1 -1 1]\n";
const DVec3 kTetraCorners[4] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};

// The faces (sub-faces) SubdivisionFaces makes of a mesh given as in RIB.
std::vector<std::unique_ptr<ParametricSurface>> LoopFaces(std::vector<int> counts, std::vector<int> indices,
                                                          std::vector<std::string> tags, std::vector<int> nArgs,
                                                          std::vector<int> ints, std::vector<float> floats,
                                                          std::vector<float> points) {
  ri::ParamList params;
  params.Add("P", ri::Declaration{ri::StorageClass::Vertex, ri::ParamType::Point}).floats = std::move(points);
  std::vector<std::unique_ptr<ParametricSurface>> faces;
  std::vector<std::string> warnings;
  SubdivisionFaces("loop", counts, indices, tags, nArgs, ints, floats, params, faces, warnings);
  EXPECT_TRUE(warnings.empty()) << warnings[0];
  return faces;
}

TEST(LoopSubdiv, ATetrahedronsLimitLiesInsideItsHullWithItsCornersAtAFifth) {
  auto faces = LoopFaces({3, 3, 3, 3}, {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2}, {}, {}, {}, {},
                         {1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1});
  ASSERT_EQ(faces.size(), 12u);  // three quadrilaterals per triangle
  double nearest = 1e9, farthest = 0;
  for (const auto& f : faces)
    for (int j = 0; j <= 8; ++j)
      for (int i = 0; i <= 8; ++i) {
        const DVec3 p = f->Eval(i / 8.0, j / 8.0);
        // Inside the hull: every barycentric weight (1 + p.v) / 4 is positive.
        for (const DVec3& v : kTetraCorners) ASSERT_GT(1 + glm::dot(p, v), 0.05) << i << " " << j;
        nearest = std::min(nearest, glm::length(p)), farthest = std::max(farthest, glm::length(p));
      }
  // Loop's limit rule for a vertex of valence 3 (beta = 3/16): 2/5 of it
  // and 1/5 of each neighbour, i.e. v / 5 here, as the corners sum to 0.
  for (const auto& f : faces) {
    const DVec3 corner = f->Eval(0, 0);
    double best = 1e9;
    for (const DVec3& v : kTetraCorners) best = std::min(best, glm::length(corner - v / 5.0));
    EXPECT_LT(best, 1e-9) << corner.x << " " << corner.y << " " << corner.z;
  }
  EXPECT_NEAR(farthest, std::sqrt(3.0) / 5, 1e-9);  // the corners are the farthest points
  EXPECT_GT(nearest, 0.2);
}

// A square [-1,1]^2 of 3x3 points cut into 8 triangles, corners sharp and
// boundaries interpolated.
const char* kFlatSquare =
    "SubdivisionMesh \"loop\" [3 3 3 3 3 3 3 3] [0 1 4  0 4 3  1 2 5  1 5 4  3 4 7  3 7 6  4 5 8  4 8 7]\n"
    "  [\"interpolateboundary\" \"corner\"] [0 0 4 1] [0 2 6 8] [10]\n"
    "  \"P\" [-1 -1 0  0 -1 0  1 -1 0  -1 0 0  0 0 0  1 0 0  -1 1 0  0 1 0  1 1 0]\n";

TEST(LoopSubdiv, AFlatTriangleMeshStaysFlatAndCoversItsPolygonWithoutCracks) {
  auto faces = LoopFaces({3, 3, 3, 3, 3, 3, 3, 3}, {0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4, 3, 4, 7, 3, 7, 6, 4, 5, 8, 4, 8, 7},
                         {"interpolateboundary", "corner"}, {0, 0, 4, 1}, {0, 2, 6, 8}, {10},
                         {-1, -1, 0, 0, -1, 0, 1, -1, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 1, 0, 0, 1, 0, 1, 1, 0});
  ASSERT_EQ(faces.size(), 24u);
  for (const auto& f : faces)
    for (int j = 0; j <= 4; ++j)
      for (int i = 0; i <= 4; ++i) {
        const DVec3 p = f->Eval(i / 4.0, j / 4.0);
        ASSERT_NEAR(p.z, 0, 1e-12);
        ASSERT_LE(std::max(std::abs(p.x), std::abs(p.y)), 1 + 1e-9);
      }
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  Rendered r = RenderRib(Ortho64() + "WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n" + kFlatSquare +
                         "WorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(rec.messages.empty()) << rec.messages[0];
  EXPECT_NEAR(Sum(r.image, 3), 4 * 256, 1e-3);  // exactly the square's 32x32 pixels
  for (int y = 16; y < 48; ++y)
    for (int x = 16; x < 48; ++x) ASSERT_EQ(r.image.At(x, y)[3], 1.f) << x << " " << y;
}

TEST(LoopSubdiv, ATetrahedronRendersAsASmoothBlobInsideItsOutline) {
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  // Seen along z, the hull's outline is the square [-1,1]^2 (the corners
  // project onto its corners); the limit's corners are at a fifth.
  Rendered r = RenderRib(Ortho64() + "WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n" +
                         std::string(kTetrahedron) + "WorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(rec.messages.empty()) << rec.messages[0];
  const double area = Sum(r.image, 3) / 256;
  EXPECT_GT(area, 4 * 0.2 * 0.2);  // more than the square through the limit's corners
  EXPECT_LT(area, 4 * 0.5 * 0.5);
  for (int y = 30; y < 34; ++y)
    for (int x = 30; x < 34; ++x) ASSERT_EQ(r.image.At(x, y)[3], 1.f) << x << " " << y;
}

TEST(LoopSubdiv, InfinitelySharpCreasesOnEveryEdgeGiveTheTetrahedronItself) {
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  // Creased edges stay straight between corner vertices and each face stays
  // in its plane: seen along z, the outline is the square [-1,1]^2.
  Rendered r = RenderRib(Ortho64() + "WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n"
                         "SubdivisionMesh \"loop\" [3 3 3 3] [0 1 2  0 3 1  0 2 3  1 3 2]\n"
                         "  [\"crease\" \"crease\" \"crease\" \"crease\"] [4 1 2 1 2 1 2 1] [0 1 2 0  0 3  1 3  2 3]\n"
                         "  [10 10 10 10] \"P\" [1 1 1  1 -1 -1  -1 1 -1  -1 -1 1]\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(rec.messages.empty()) << rec.messages[0];
  EXPECT_NEAR(Sum(r.image, 3), 4 * 256, 4 * 256 * 0.005);
  for (int y = 17; y < 47; ++y)
    for (int x = 17; x < 47; ++x) ASSERT_EQ(r.image.At(x, y)[3], 1.f) << x << " " << y;
}

}  // namespace
}  // namespace shl::reyes
