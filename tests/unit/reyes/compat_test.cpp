// RIB written for other renderers, rendered: undeclared shader parameters
// typed by the shader that receives them.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/reyestest.h"
#include "tests/unit/sl/services_testutil.h"

namespace shl::reyes {
namespace {

using sl::testing::Recorder;

TEST(RenderCompat, UndeclaredShaderParametersAreTypedByTheShader) {
  std::ofstream(TestDir() + "tinted.sl")
      << "surface tinted(color tint = 1; float gain = 1; string label = \"\"; float weights[3] = {0, 0, 0};\n"
         "               point where = 0) {\n"
         "  float half = 1;\n"
         "  if (label == \"half\") half = 0.5;\n"
         "  Ci = tint * gain * half * (weights[0] + weights[1] + weights[2]);\n"
         "  Oi = 1;\n"
         "  if (zcomp(where) != 5) Ci = color(0, 1, 1);\n"
         "}\n";
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  // "where" is a point in the RIB's current space: the shader sees it in camera space.
  Rendered r = RenderRib(
      "Format 16 16 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\n"
      "WorldBegin\nTranslate 0 0 5\n"
      "Surface \"tinted\" \"tint\" [1 0.5 0.25] \"gain\" 2 \"label\" \"half\" \"weights\" [0.25 0.25 0.5]"
      " \"where\" [0 0 0]\n"
      "Polygon \"P\" [-2 -2 0  2 -2 0  2 2 0  -2 2 0]\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(rec.messages.empty()) << rec.messages[0];
  const float* c = r.image.At(8, 8);
  EXPECT_NEAR(c[0], 1.0, 1e-5);
  EXPECT_NEAR(c[1], 0.5, 1e-5);
  EXPECT_NEAR(c[2], 0.25, 1e-5);
}

TEST(RenderCompat, AnUndeclaredParameterOfTheWrongKindIsOneWarningAndTheShaderStillRuns) {
  std::ofstream(TestDir() + "labelled.sl") << "surface labelled(string label = \"\") { Ci = 1; Oi = 1; }\n";
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  Rendered r = RenderRib(
      "Format 8 8 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nWorldBegin\nTranslate 0 0 5\n"
      "Surface \"labelled\" \"label\" [3]\nPolygon \"P\" [-2 -2 0  2 -2 0  2 2 0  -2 2 0]\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(rec.messages.size(), 1u);
  EXPECT_NE(rec.messages[0].find("\"label\" of \"labelled\" needs a string"), std::string::npos) << rec.messages[0];
  EXPECT_NEAR(r.image.At(4, 4)[0], 1.0, 1e-5);
}

// Orthographic 64x64 view of [-2,2]^2 (a pixel is 1/16 unit), eye at z = 0.
std::string Ortho64() {
  return "Format 64 64 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -2 2 -2 2\n"
         "PixelSamples 2 2\nPixelFilter \"box\" 1 1\n";
}

TEST(RenderCompat, ObjectInstancesTakeTheTransformAndAttributesOfTheInstanceCall) {
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  // A unit square, red inside its definition; instanced left (under a green
  // constant surface) and right (under the default colour, scaled by 2 in y).
  Rendered r = RenderRib(Ortho64() +
                         "WorldBegin\nTranslate 0 0 5\n"
                         "AttributeBegin\nTranslate 0 1.5 0\n"  // ignored: the instance call's transform counts
                         "ObjectBegin 1\nAttributeBegin\nColor [1 0 0]\n"
                         "Polygon \"P\" [-0.5 -0.5 0  0.5 -0.5 0  0.5 0.5 0  -0.5 0.5 0]\nAttributeEnd\n"
                         "Polygon \"P\" [-0.125 -0.125 -0.5  0.125 -0.125 -0.5  0.125 0.125 -0.5  -0.125 0.125 -0.5] \"Cs\" [0 0 1 0 0 1 0 0 1 0 0 1]\n"
                         "ObjectEnd\nAttributeEnd\n"
                         "Surface \"constant\"\n"
                         "AttributeBegin\nTranslate -1 0 -1\nObjectInstance 1\nAttributeEnd\n"
                         "AttributeBegin\nTranslate 1 0 -1\nScale 1 2 1\nObjectInstance 1\nAttributeEnd\n"
                         "WorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(rec.messages.empty()) << rec.messages[0];
  // Areas: 16x16 pixels, and 16x32 for the scaled one.
  EXPECT_NEAR(Sum(r.image, 3), 256 + 512, 1e-3);
  // Red from inside the definition, the small blue square in front of it at the centre of each.
  const float* left = r.image.At(32 - 16 - 6, 32);
  EXPECT_NEAR(left[0], 1, 1e-5);
  EXPECT_NEAR(left[2], 0, 1e-5);
  EXPECT_NEAR(r.image.At(32 - 16, 32)[2], 1, 1e-5);
  EXPECT_NEAR(r.image.At(32 + 16, 32 + 12)[0], 1, 1e-5);  // the scaled instance reaches 16 pixels down
  EXPECT_EQ(r.image.At(32 + 16, 32 + 18)[3], 0);
  EXPECT_EQ(r.image.At(32, 32)[3], 0);  // nothing where the definition was written
}

TEST(RenderCompat, ObjectInstanceOfAnUnknownObjectIsOneWarning) {
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  Rendered r = RenderRib(Ortho64() + "WorldBegin\nObjectInstance 7\nObjectInstance 7\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(rec.messages.size(), 1u);
  EXPECT_NE(rec.messages[0].find("ObjectInstance: no object \"7\" defined"), std::string::npos) << rec.messages[0];
}

TEST(RenderCompat, DelayedReadArchiveReadsTheArchiveInsideAnAttributeBlock) {
  const std::string archive = TestDir() + "disk.rib";
  std::ofstream(archive) << "Declare \"tint\" \"color\"\nColor [0 1 0]\nDisk 0 1 360\n";
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  Rendered r = RenderRib(Ortho64() + "WorldBegin\nSurface \"constant\"\nColor [1 0 0]\nTranslate 0 0 5\n"
                         "Procedural \"DelayedReadArchive\" [\"" + archive + "\"] [-1 1 -1 1 0 0]\n"
                         "Translate 1.5 1.5 -1\nPolygon \"P\" [-0.25 -0.25 0  0.25 -0.25 0  0.25 0.25 0  -0.25 0.25 0]\n"
                         "WorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(rec.messages.empty()) << rec.messages[0];
  EXPECT_NEAR(Sum(r.image, 1), kPi * 256, kPi * 256 * 0.01);  // the green disk
  EXPECT_NEAR(r.image.At(32, 32)[1], 1, 1e-5);
  EXPECT_NEAR(r.image.At(56, 8)[0], 1, 1e-5);  // the archive's Color did not leak
  EXPECT_NEAR(r.image.At(56, 8)[1], 0, 1e-5);
}

TEST(RenderCompat, RunProgramReadsTheRibTheProgramWritesForItsDetailAndData) {
  const std::string dir = TestDir();
  std::filesystem::remove(dir + "detail.txt");
  // Reads "detail data", records the detail, answers with a disk of radius `data`.
  std::ofstream(dir + "disks.sh") << "read detail radius\necho $detail > detail.txt\n"
                                     "echo \"Disk 0 $radius 360\"\nprintf '\\377'\nsleep 0\n";
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  Rendered r = RenderRib(Ortho64() + "WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n"
                         "Procedural \"RunProgram\" [\"sh disks.sh\" \"0.5\"] [-0.5 0.5 -0.5 0.5 0 0]\n"
                         "Procedural \"RunProgram\" [\"no-such-program-here\" \"1\"] [-1 1 -1 1 0 0]\n"
                         "Procedural \"DynamicLoad\" [\"menger\" \"4\"] [-1 1 -1 1 0 0]\n"
                         "WorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_NEAR(Sum(r.image, 3), kPi * 64, kPi * 64 * 0.02);  // radius 0.5: 8 pixels
  std::ifstream detail(dir + "detail.txt");
  double area = 0;
  detail >> area;
  EXPECT_EQ(area, 256);  // the bound covers 16x16 pixels
  // The DSO is looked for at the request, the program runs when the frame renders.
  ASSERT_EQ(rec.messages.size(), 2u);
  EXPECT_NE(rec.messages[0].find("Procedural \"DynamicLoad\": DSO \"menger\" not found on the procedural search path"),
            std::string::npos) << rec.messages[0];
  EXPECT_NE(rec.messages[1].find("Procedural \"RunProgram\": \"no-such-program-here\" could not be run"),
            std::string::npos) << rec.messages[1];
}

}  // namespace
}  // namespace shl::reyes