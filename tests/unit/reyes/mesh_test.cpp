// Polygon meshes as one primitive of face ranges (polygonmesh.h): the same
// pixels as the faces given one request each (which stay one primitive per
// face), one primitive in the frame's count, every face of a mesh that puts
// more pieces in one bucket than the hider's per-primitive limit, and the
// ray-tracing scene's triangles.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/reyes/polygonmesh.h"
#include "renderer/reyes/raytracing.h"
#include "tests/unit/reyes/reyestest.h"
#include "tests/unit/sl/services_testutil.h"
#include "util/error.h"

namespace shl::reyes {
namespace {

struct Recorded {
  sl::testing::Recorder rec;
  ScopedErrorHandler scope{&rec};
};

// A rippled height field of nx x ny quads, each cut into two triangles,
// with a colour per vertex: as one PointsPolygons, or as one Polygon per
// triangle.
struct HeightField {
  int nx, ny;
  double x0, x1, z0, z1;  // extent in x and z; the height is y
  DVec3 Point(int i, int j) const {
    const double x = x0 + (x1 - x0) * i / nx, z = z0 + (z1 - z0) * j / ny;
    return {x, 0.05 * std::sin(7 * x) * std::cos(5 * z), z};
  }
  DVec3 Colour(int i, int j) const { return {double(i) / nx, double(j) / ny, 0.5}; }
  std::vector<std::array<int, 6>> Triangles() const {  // (i, j) pairs of three corners
    std::vector<std::array<int, 6>> t;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        t.push_back({i, j, i + 1, j, i + 1, j + 1});
        t.push_back({i, j, i + 1, j + 1, i, j + 1});
      }
    return t;
  }
  static std::string Triple(const DVec3& p) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.6f %.6f %.6f ", p.x, p.y, p.z);
    return buf;
  }
  std::string Mesh() const {
    std::string counts, idx, P, Cs;
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) P += Triple(Point(i, j)), Cs += Triple(Colour(i, j));
    for (const auto& t : Triangles()) {
      counts += "3 ";
      for (int c = 0; c < 3; ++c) idx += std::to_string(t[size_t(2 * c + 1)] * (nx + 1) + t[size_t(2 * c)]) + " ";
    }
    return "PointsPolygons [" + counts + "] [" + idx + "] \"P\" [" + P + "] \"Cs\" [" + Cs + "]\n";
  }
  std::string Polygons() const {
    std::string out;
    for (const auto& t : Triangles()) {
      std::string P, Cs;
      for (int c = 0; c < 3; ++c) {
        P += Triple(Point(t[size_t(2 * c)], t[size_t(2 * c + 1)]));
        Cs += Triple(Colour(t[size_t(2 * c)], t[size_t(2 * c + 1)]));
      }
      out += "Polygon \"P\" [" + P + "] \"Cs\" [" + Cs + "]\n";
    }
    return out;
  }
};

// Renders rib (a frame whose world the caller closes) and keeps the frame's report.
struct Frame {
  Rendered r;
  FrameReport report;
};
Frame Render(const std::string& rib, int threads = 2) {
  Frame f;
  const std::string out = TestDir() + "mesh.tif";
  RendererConfig config;
  config.ribDir = TestDir();
  config.standardShaderPath = SHL_SOURCE_DIR "/shaders";
  config.displayOverride = out;
  ThreadLimit limit(threads);
  Renderer renderer(config);
  Status s = ri::ParseRibString(rib, renderer);
  if (!s.ok() || !renderer.Result().ok()) {
    f.r.error = s.ok() ? renderer.Result().message() : s.message();
    return f;
  }
  if (!renderer.Frames().empty()) f.report = renderer.Frames().back();
  auto img = ReadImage(out);
  if (!img) f.r.error = img.message();
  else f.r.image = std::move(*img);
  return f;
}

std::string Scene(const std::string& camera, const std::string& geometry) {
  return "Format 96 72 1\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 50\n" + camera +
         "WorldBegin\nLightSource \"distantlight\" 1 \"from\" [1 2 -1] \"to\" [0 0 0]\n"
         "LightSource \"ambientlight\" 2 \"intensity\" 0.2\nSurface \"plastic\"\n" +
         geometry + "WorldEnd\n";
}

// Largest difference of any channel of any pixel.
float MaxDifference(const Image& a, const Image& b) {
  float d = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(a.At(x, y)[c] - b.At(x, y)[c]));
  return d;
}

// The field as one PointsPolygons and as one Polygon per face, both
// rendered without errors or messages.
std::pair<Frame, Frame> MeshAndFaces(const HeightField& field, const std::string& camera) {
  Recorded quiet;
  std::pair<Frame, Frame> out{Render(Scene(camera, field.Mesh())), Render(Scene(camera, field.Polygons()))};
  EXPECT_TRUE(out.first.r.error.empty()) << out.first.r.error;
  EXPECT_TRUE(out.second.r.error.empty()) << out.second.r.error;
  EXPECT_TRUE(quiet.rec.messages.empty()) << quiet.rec.messages[0];
  return out;
}

TEST(PolygonMesh, RendersTheSamePixelsAsItsFacesOneRequestEach) {
  const HeightField field{24, 16, -1.5, 1.5, -1, 1};
  const std::string camera = "Translate 0 -0.2 2.6\nRotate -30 1 0 0\n";
  auto [mesh, faces] = MeshAndFaces(field, camera);
  // One primitive against one per triangle, the same micropolygons.
  EXPECT_EQ(mesh.report.primitives, 1);
  EXPECT_EQ(faces.report.primitives, 2 * 24 * 16);
  EXPECT_EQ(mesh.report.micropolygons, faces.report.micropolygons);
  EXPECT_GT(ChannelSum(mesh.r.image, 3), 0.4 * 96 * 72);  // the field fills much of the view
  EXPECT_EQ(MaxDifference(mesh.r.image, faces.r.image), 0.f);
}

// A floor that runs from behind the camera to far in front: the mesh's
// ranges that reach the eye plane split without using up the eye splits,
// so its faces are eye-split as they are one request each.
TEST(PolygonMesh, AFloorThroughTheEyePlaneRendersAsItsFaces) {
  const HeightField field{8, 40, -3, 3, -4, 30};
  const std::string camera = "Translate 0 -0.4 0\n";
  auto [mesh, faces] = MeshAndFaces(field, camera);
  // The lower half of the view is floor (up to the horizon, at the centre
  // row, less what the far edge leaves out).
  EXPECT_GT(ChannelSum(mesh.r.image, 3), 0.4 * 96 * 72);
  // Pieces are taken in another order (nearest range first, not nearest
  // face first), so occlusion culling skips a few other grids.
  EXPECT_NEAR(double(mesh.report.micropolygons), double(faces.report.micropolygons), 0.005 * faces.report.micropolygons);
  // Far faces smaller than a micropolygon (up to two micropolygon sides
  // long) dice together, one micropolygon each, where alone they dice into
  // two or four: their colours may differ by one step of 8 bits.
  EXPECT_LE(MaxDifference(mesh.r.image, faces.r.image), 1.f / 255);
}

// 320 x 240 quads (153,600 triangles) in one 16x16 bucket: more pieces
// than the hider allows one primitive per bucket (65,536), which the limit
// counts per face. Orthographic, flat: the covered area is exact.
TEST(PolygonMesh, AMeshOfMoreFacesThanThePieceLimitRendersWhole) {
  const int nx = 320, ny = 240;
  std::string counts, idx, P;
  counts.reserve(size_t(nx) * ny * 2), idx.reserve(size_t(nx) * ny * 16), P.reserve(size_t(nx + 1) * (ny + 1) * 24);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) P += std::to_string(-0.8 + 1.6 * i / nx) + " " + std::to_string(-0.6 + 1.2 * j / ny) + " 1 ";
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
      counts += "4 ";
      idx += std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + " " + std::to_string(d) + " ";
    }
  Recorded quiet;
  Frame f = Render("Format 16 16 1\nPixelSamples 2 2\nProjection \"orthographic\"\nShadingRate 4\nWorldBegin\n"
                   "Surface \"constant\"\nPointsPolygons [" + counts + "] [" + idx + "] \"P\" [" + P + "]\nWorldEnd\n");
  ASSERT_TRUE(f.r.error.empty()) << f.r.error;
  EXPECT_TRUE(quiet.rec.messages.empty()) << quiet.rec.messages[0];  // no piece dropped
  // 1.6 x 1.2 of the 2 x 2 screen: 48% of 256 pixels.
  EXPECT_NEAR(ChannelSum(f.r.image, 3), 0.48 * 256, 0.5);
}

// The ray-tracing scene splits a mesh down to its faces: two triangles per
// face patch (a triangle's second one has no area), in camera space.
TEST(PolygonMesh, TessellatesForRaysIntoItsFaces) {
  auto data = std::make_shared<PolygonMeshData>();
  // A triangle and a concave quad (an arrowhead: two triangles): three patches.
  const int n[2] = {3, 4}, loops[2] = {1, 1};
  const int verts[7] = {0, 1, 2, 3, 4, 5, 6};
  ri::Param& P = data->params.Add("P", ri::Declaration{});
  P.floats = {0, 0, 0, 1, 0, 0, 1, 1, 0, 3, 0, 0, 5, 1, 0, 3, 2, 0, 4, 1, 0};
  ASSERT_EQ(PolygonFacePatches(data->params, loops, n, verts, data->patches), 0);
  ASSERT_EQ(data->patches.size(), 3u);
  data->vertices.assign(verts, verts + 7);
  PolygonMesh mesh;
  mesh.mesh = data;
  mesh.hi = 3;
  mesh.attributes = std::make_shared<Attributes>();
  mesh.cameraFromObject = Xform::Translate(0, 0, 5);
  TriangleMesh tris;
  TessellateForRays(mesh, tris);
  // Each patch is a triangle (one edge collapsed): one triangle, not its
  // zero-area twin.
  EXPECT_EQ(tris.indices.size(), 3u * 1 * 3);
  ASSERT_EQ(tris.positions.size(), 3u * 4);
  for (const Vec3& p : tris.positions) EXPECT_EQ(p.z, 5.f);
  EXPECT_EQ(tris.positions.back(), Vec3(4, 1, 5));  // the last patch's last corner
  // The bound of the whole range is the box of the points, moved.
  const Box b = mesh.CameraBound();
  EXPECT_NEAR(b.lo.x, 0, 1e-6);
  EXPECT_NEAR(b.hi.y, 2, 1e-6);
  EXPECT_NEAR(b.lo.z, 5, 1e-6);
}

}  // namespace
}  // namespace shl::reyes
