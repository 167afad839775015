// The ray scene's trace space (renderer/reyes/tracespace.h): camera space
// turned to the world's axes, in which Embree holds the geometry; rays and
// hits keep their camera-space meaning.
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "raytrace/scene.h"
#include "renderer/reyes/tracespace.h"
#include "tests/unit/reyes/raytest.h"
#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

// A camera tilted down by 30 degrees and turned by 20 about its view axis,
// 5 units from the world's origin.
Xform TiltedCamera() {
  return Xform::Rotate(-30, DVec3(1, 0, 0)).Then(Xform::Rotate(20, DVec3(0, 0, 1))).Then(Xform::Translate(0, 0.3, 5));
}

void ExpectNear(const Vec3& a, const Vec3& b, float tol, const char* what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

TEST(TraceSpace, TurnsTheWorldsAxesBackToTheAxes) {
  const Xform cameraFromWorld = TiltedCamera();
  const TraceSpace space = TraceSpace::AlignedWith(cameraFromWorld);
  ASSERT_TRUE(space.Rotated());
  const DVec3 axes[3] = {DVec3(1, 0, 0), DVec3(0, 1, 0), DVec3(0, 0, 1)};
  for (const DVec3& w : axes) ExpectNear(space.FromCamera(Vec3(cameraFromWorld.Vector(w))), Vec3(w), 1e-6f, "axis");
  const Vec3 v(0.3f, -1.2f, 2.5f);
  ExpectNear(space.ToCamera(space.FromCamera(v)), v, 1e-6f, "round trip");
}

TEST(TraceSpace, LeftHandedCameraIsTurnedNotMirrored) {
  // RenderMan's usual camera transform mirrors z: the trace space keeps the
  // world's x and y and takes z = x cross y, so windings (and Embree's Ng)
  // stay those of camera space.
  const Xform cameraFromWorld = Xform::Scale(1, 1, -1).Then(TiltedCamera());
  const TraceSpace space = TraceSpace::AlignedWith(cameraFromWorld);
  ASSERT_TRUE(space.Rotated());
  const Vec3 x = space.FromCamera(Vec3(1, 0, 0)), y = space.FromCamera(Vec3(0, 1, 0)), z = space.FromCamera(Vec3(0, 0, 1));
  EXPECT_NEAR(glm::dot(glm::cross(x, y), z), 1.0f, 1e-6f);
  ExpectNear(space.FromCamera(Vec3(cameraFromWorld.Vector(DVec3(0, 1, 0)))), Vec3(0, 1, 0), 1e-6f, "world y");
  ExpectNear(space.FromCamera(Vec3(cameraFromWorld.Vector(DVec3(0, 0, 1)))), Vec3(0, 0, -1), 1e-6f, "world z");
}

TEST(TraceSpace, AlignedOrDegenerateCamerasStayInCameraSpace) {
  EXPECT_FALSE(TraceSpace::AlignedWith(Xform::Translate(1, 2, 3)).Rotated());
  EXPECT_FALSE(TraceSpace::AlignedWith(Xform::Scale(2, 2, 2)).Rotated());
  EXPECT_FALSE(TraceSpace::AlignedWith(Xform::Scale(0, 0, 0)).Rotated());
}

// The same triangles traced in camera space and in the trace space give
// the same answers: hit or miss, t, and the camera-space normal.
TEST(TraceSpace, HitsAreThoseOfCameraSpace) {
  TriangleMesh mesh;
  mesh.positions = {Vec3(-1, -1, 4), Vec3(1, -1, 4.5f), Vec3(0, 1, 5), Vec3(-1, 1, 3), Vec3(1, 1, 3.5f)};
  mesh.indices = {0, 1, 2, 0, 2, 3, 2, 1, 4};
  const TraceSpace space = TraceSpace::AlignedWith(TiltedCamera());
  TriangleMesh turned = mesh;
  space.FromCamera(turned);
  Scene camera, trace;
  ASSERT_TRUE(bool(camera.AddMesh(mesh)));
  ASSERT_TRUE(bool(trace.AddMesh(turned)));
  ASSERT_TRUE(camera.Commit().ok());
  ASSERT_TRUE(trace.Commit().ok());
  std::vector<Ray> rays;
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 9; ++i)
      rays.emplace_back(Vec3(0.1f, -0.2f, 0), glm::normalize(Vec3(-0.3f + 0.075f * float(i), -0.3f + 0.075f * float(j), 1)),
                        0.0f, std::numeric_limits<float>::infinity());
  std::vector<Hit> expected(rays.size()), got(rays.size());
  camera.Intersect(rays, expected);
  space.Intersect(trace, rays, got);
  int hits = 0;
  for (size_t k = 0; k < rays.size(); ++k) {
    ASSERT_EQ(expected[k].Valid(), got[k].Valid()) << k;
    if (!got[k].Valid()) continue;
    ++hits;
    EXPECT_NEAR(got[k].t, expected[k].t, 1e-5f * expected[k].t);
    EXPECT_EQ(got[k].primitive, expected[k].primitive);
    ExpectNear(glm::normalize(got[k].ng), glm::normalize(expected[k].ng), 1e-5f, "normal");
  }
  EXPECT_GT(hits, 20);
  EXPECT_LT(hits, int(rays.size()));  // some miss, so both answers are tested
  std::vector<Ray> a = rays, b = rays;
  camera.Occluded(a);
  space.Occluded(trace, b);
  for (size_t k = 0; k < rays.size(); ++k) {
    EXPECT_EQ(a[k].Blocked(), b[k].Blocked()) << k;
    ExpectNear(b[k].Direction(), rays[k].Direction(), 0, "the caller's rays are left in camera space");
  }
}

// Through the renderer, with a tilted camera (so the scene is turned):
// occlusion at the centre of a ground under a coaxial disk is the disk's
// form factor r^2 / (r^2 + h^2) (of a 24-gon: the ray scene's disk), and gather's "primitive:N" of the disk
// above is the world's -z seen from the camera.
TEST(TraceSpace, TiltedCameraTracesTheWorld) {
  std::ofstream(TestDir() + "tiltocc.sl")
      << "surface tiltocc() {\n"
         "  normal up = normalize(ntransform(\"world\", \"current\", normal(0, 0, 1)));\n"
         "  vector hitN = 0;\n"
         "  float down = 0;\n"
         "  gather(\"\", P, up, 0.2, 16, \"primitive:N\", hitN) { down += -(normalize(hitN) . up); }\n"
         "  Ci = color(occlusion(P, up, 1024), down / 16, 0); Oi = 1;\n"
         "}\n";
  const Rendered r = RenderRib(raytest::TiltedGroundUnderDisk("tiltocc"));
  ASSERT_EQ(r.error, "");
  const float* centre = r.image.At(16, 16);  // a pixel small enough to be the ground's centre
  const double area = 24 / (2 * kPi) * std::sin(2 * kPi / 24);  // of the 24-gon in the unit circle
  EXPECT_NEAR(centre[0], area / (area + 0.64), 0.015);
  EXPECT_NEAR(centre[1], 1.0, 1e-4);
}

}  // namespace
}  // namespace shl::reyes
