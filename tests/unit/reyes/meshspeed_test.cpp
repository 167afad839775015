// Polygon meshes whose faces are smaller than a micropolygon dice a range
// of faces as one grid (polygonmesh.h): one micropolygon per face, the
// faces sharing the mesh's points exactly, shaded together with one row
// beyond each face for the shaders' differences.
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/reyestest.h"
#include "tests/unit/sl/services_testutil.h"
#include "util/error.h"

namespace shl::reyes {
namespace {

struct Recorded {
  sl::testing::Recorder rec;
  ScopedErrorHandler scope{&rec};
};

// nx x ny square faces of side h on the plane z = 1, centred on the axis,
// with a colour per vertex linear in x and y (red = x + 0.5, green =
// y + 0.5); each square as two triangles when triangles is set (each
// starting from its second corner when turned is: then the renderer turns
// them back to share points with the face before).
std::string FlatMesh(int nx, int ny, double h, bool triangles, const std::string& extra = "", bool turned = false) {
  std::string counts, idx, P, Cs;
  const double x0 = -0.5 * nx * h, y0 = -0.5 * ny * h;
  char buf[128];
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = x0 + i * h, y = y0 + j * h;
      std::snprintf(buf, sizeof buf, "%.7f %.7f 1 ", x, y);
      P += buf;
      std::snprintf(buf, sizeof buf, "%.7f %.7f 0.25 ", x + 0.5, y + 0.5);
      Cs += buf;
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
      if (triangles) {
        counts += "3 3 ";
        const int t[6] = {a, b, c, a, c, d};
        for (int k = 0; k < 6; ++k) idx += std::to_string(t[turned ? (k / 3) * 3 + (k + 1) % 3 : k]) + " ";
      } else {
        counts += "4 ";
        idx += std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + " " + std::to_string(d) + " ";
      }
    }
  return "PointsPolygons [" + counts + "] [" + idx + "] \"P\" [" + P + "] \"Cs\" [" + Cs + "]" + extra + "\n";
}

// An orthographic frame of w x h pixels over the screen [-1,1] x [-h/w, h/w].
std::string Frame(int w, int h, const std::string& world, const std::string& options = "") {
  return "Format " + std::to_string(w) + " " + std::to_string(h) + " 1\nScreenWindow -1 1 " +
         std::to_string(-double(h) / w) + " " + std::to_string(double(h) / w) +
         "\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\n" + options + "Projection \"orthographic\"\nWorldBegin\n" +
         world + "WorldEnd\n";
}

// 128 x 96 squares (24,576 triangles) of a quarter pixel a side fill the
// middle of a 64 x 48 image: their faces dice a few hundred at a time, one
// micropolygon each, and cover the image's middle without a crack: every
// pixel inside is opaque, the covered area is the mesh's, and each pixel
// has the colour of its centre (the colours are linear in position).
TEST(MeshSpeed, SmallFacesDiceTogetherWithoutCracks) {
  for (bool turned : {false, true}) {
    SCOPED_TRACE(turned ? "triangles from their second corner" : "triangles as generated");
    const int nx = 128, ny = 96;
    const double h = 1.0 / 128;  // screen units: 32 pixels per unit, so h is a quarter pixel
    Recorded quiet;
    FrameReport report;
    Rendered r =
        RenderRib(Frame(64, 48, "Surface \"constant\"\n" + FlatMesh(nx, ny, h, true, "", turned)), 2, nullptr, &report);
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_TRUE(quiet.rec.messages.empty()) << quiet.rec.messages[0];
    EXPECT_EQ(report.micropolygons, 2 * nx * ny);  // one per triangle
    EXPECT_LT(report.grids, 2 * nx * ny / 64);  // hundreds of faces per grid, not one
    // The mesh covers 1 x 0.75 screen units: 32 x 24 pixels in the middle.
    EXPECT_NEAR(ChannelSum(r.image, 3), 32.0 * 24, 1e-3);
    for (int y = 12; y < 36; ++y)
      for (int x = 16; x < 48; ++x) {
        const float* p = r.image.At(x, y);
        ASSERT_EQ(p[3], 1.f) << x << "," << y;  // no sample falls through between faces
        // Pixel centre in screen units (y up), and the colour there.
        const double sx = (x + 0.5 - 32) / 32, sy = (24 - (y + 0.5)) / 32;
        EXPECT_NEAR(p[0], sx + 0.5, 0.01) << x << "," << y;
        EXPECT_NEAR(p[1], sy + 0.5, 0.01) << x << "," << y;
      }
    for (int x = 0; x < 64; ++x) EXPECT_EQ(r.image.At(x, 5)[3], 0.f);  // nothing drawn above the mesh
  }
}

// Faces that would dice into one micropolygon each on their own give the
// same pixels whether they dice alone (one Polygon each) or together.
TEST(MeshSpeed, FacesTogetherGiveThePixelsOfFacesAlone) {
  const int nx = 24, ny = 18;
  const double h = 1.0 / 40;  // 0.8 pixels a side
  std::string polygons;
  {
    char buf[256];
    const double x0 = -0.5 * nx * h, y0 = -0.5 * ny * h;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double xa = x0 + i * h, ya = y0 + j * h, xb = xa + h, yb = ya + h;
        std::snprintf(buf, sizeof buf,
                      "Polygon \"P\" [%.7f %.7f 1 %.7f %.7f 1 %.7f %.7f 1 %.7f %.7f 1] "
                      "\"Cs\" [%.7f %.7f 0.25 %.7f %.7f 0.25 %.7f %.7f 0.25 %.7f %.7f "
                      "0.25]\n",
                      xa, ya, xb, ya, xb, yb, xa, yb, xa + 0.5, ya + 0.5, xb + 0.5, ya + 0.5, xb + 0.5, yb + 0.5,
                      xa + 0.5, yb + 0.5);
        polygons += buf;
      }
  }
  const std::string light =
      "LightSource \"distantlight\" 1 \"from\" [0 0 0] "
      "\"to\" [0.3 0.2 1]\nSurface \"matte\"\n";
  Recorded quiet;
  FrameReport meshReport, facesReport;
  Rendered mesh = RenderRib(Frame(64, 48, light + FlatMesh(nx, ny, h, false)), 2, nullptr, &meshReport);
  Rendered faces = RenderRib(Frame(64, 48, light + polygons), 2, nullptr, &facesReport);
  ASSERT_TRUE(mesh.error.empty()) << mesh.error;
  ASSERT_TRUE(faces.error.empty()) << faces.error;
  EXPECT_TRUE(quiet.rec.messages.empty()) << quiet.rec.messages[0];
  EXPECT_EQ(meshReport.micropolygons, nx * ny);
  EXPECT_EQ(facesReport.micropolygons, nx * ny);
  EXPECT_EQ(facesReport.grids, nx * ny);
  EXPECT_LT(meshReport.grids, 8);
  EXPECT_GT(ChannelSum(mesh.image, 3), 0);
  float worst = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(mesh.image.At(x, y)[c] - faces.image.At(x, y)[c]));
  EXPECT_EQ(worst, 0.f);
}

// The shaders' differences stay within each face: area(P) of a square face
// of side h is h^2 at every one of its corners, the far ones included
// (their Dv reaches the row diced beyond the face, not the next face).
TEST(MeshSpeed, DifferencesStayWithinEachFace) {
  const int nx = 40, ny = 30;
  const double h = 1.0 / 64;  // half a pixel a side
  std::ofstream(TestDir() + "faceArea.sl") << "surface faceArea(float side = 1) {\n"
                                              "  Oi = 1;\n  Ci = area(P) / (side * side);\n}\n";
  char surface[128];
  std::snprintf(surface, sizeof surface, "Surface \"faceArea\" \"float side\" [%.9f]\n", h);
  Recorded quiet;
  FrameReport report;
  Rendered r = RenderRib(Frame(64, 48, surface + FlatMesh(nx, ny, h, false)), 2, nullptr, &report);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(quiet.rec.messages.empty()) << quiet.rec.messages[0];
  EXPECT_LT(report.grids, 16);
  int inside = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      if (r.image.At(x, y)[3] == 1.f) {
        ++inside;
        EXPECT_NEAR(r.image.At(x, y)[0], 1.0, 1e-3) << x << "," << y;
      }
  EXPECT_GT(inside, 15 * 10);
}

// A shader that bakes sees every face diced alone (bake3d takes a grid's
// cells for micropolygons), and a moving mesh moves face by face.
TEST(MeshSpeed, BakingShadersAndMotionKeepOneGridPerFace) {
  const int nx = 16, ny = 12;
  const double h = 1.0 / 64;
  std::ofstream(TestDir() + "faceBake.sl") << "surface faceBake() {\n  Ci = Cs;\n  Oi = 1;\n"
                                              "  bake3d(\"" +
                                                  TestDir() +
                                                  "faces.ptc\", \"Ci\", P, N, \"interpolate\", 1, \"Ci\", Ci);\n}\n";
  Recorded quiet;
  FrameReport baked, moving;
  Rendered a = RenderRib(Frame(64, 48, "Surface \"faceBake\"\n" + FlatMesh(nx, ny, h, false)), 2, nullptr, &baked);
  ASSERT_TRUE(a.error.empty()) << a.error;
  EXPECT_EQ(baked.grids, nx * ny);
  Rendered b = RenderRib(Frame(64, 48,
                               "Surface \"constant\"\nMotionBegin [0 1]\nTranslate 0 0 "
                               "0\nTranslate 0.01 0 0\nMotionEnd\n" +
                                   FlatMesh(nx, ny, h, false),
                               "Shutter 0 1\n"),
                         2, nullptr, &moving);
  ASSERT_TRUE(b.error.empty()) << b.error;
  EXPECT_EQ(moving.grids, nx * ny);
}

}  // namespace
}  // namespace shl::reyes
