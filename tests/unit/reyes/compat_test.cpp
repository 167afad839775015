// RIB written for other renderers, rendered: undeclared shader parameters
// typed by the shader that receives them.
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

}  // namespace
}  // namespace shl::reyes
