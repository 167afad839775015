#include "ptc/ptccamera.h"

#include <gtest/gtest.h>

namespace shl {
namespace {

TEST(PtcCamera, LookAtFollowsRenderManConventions) {
  const PtcCamera cam = PtcCamera::LookAt({0, 0, -5}, {0, 0, 0}, {0, 1, 0}, 90, 200, 100);
  DVec3 r;
  ASSERT_TRUE(cam.Project({0, 0, 0}, r));
  EXPECT_NEAR(r.x, 100, 1e-9);
  EXPECT_NEAR(r.y, 50, 1e-9);
  EXPECT_NEAR(r.z, 5, 1e-9);
  // fov 90 on the shorter (vertical) side: y = +5 at depth 5 is the top edge.
  ASSERT_TRUE(cam.Project({0, 5, 0}, r));
  EXPECT_NEAR(r.y, 0, 1e-9);
  // Right-handed world seen by the left-handed eye: looking down +z with +y
  // up, world -x is to the right; the screen window is 2:1.
  ASSERT_TRUE(cam.Project({-5, 0, 0}, r));
  EXPECT_NEAR(r.x, 150, 1e-9);
  EXPECT_LT(glm::determinant(DMat3(cam.worldToEye)), 0);
  EXPECT_FALSE(cam.Project({0, 0, -6}, r));  // behind the eye

  // Rays go back through what Project maps.
  DVec3 o, d;
  ASSERT_TRUE(cam.Ray(150, 0, o, d));
  EXPECT_NEAR(glm::length(o - DVec3(0, 0, -5)), 0, 1e-9);
  const DVec3 hit = o + d * (5 / d.z);
  EXPECT_NEAR(hit.x, -5, 1e-9);
  EXPECT_NEAR(hit.y, 5, 1e-9);

  // Through a header and back: the same projection, in float precision.
  PtcHeader h;
  cam.ToHeader(h);
  EXPECT_EQ(h.format, (std::array<float, 3>{200, 100, 1}));
  EXPECT_FLOAT_EQ(h.world2eye[14], 5);  // row-vector convention: translation in 12..14
  auto back = PtcCamera::FromHeader(h);
  ASSERT_TRUE(back) << back.message();
  ASSERT_TRUE(back->Project({1, 2, 3}, r));
  DVec3 r2;
  ASSERT_TRUE(cam.Project({1, 2, 3}, r2));
  EXPECT_NEAR(r.x, r2.x, 1e-4);
  EXPECT_NEAR(r.y, r2.y, 1e-4);
  PtcHeader flat;
  flat.world2eye.fill(0);
  EXPECT_FALSE(PtcCamera::FromHeader(flat, 10, 10));
}

}  // namespace
}  // namespace shl
