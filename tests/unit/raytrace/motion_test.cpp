// Moving meshes (Scene::AddMovingMesh): a ray's time picks the position,
// linear between the time steps.
#include <gtest/gtest.h>

#include "raytrace/scene.h"

namespace shl {
namespace {

// A unit square at z = 1 over x in [x0, x0 + 1], y in [-0.5, 0.5].
TriangleMesh Square(float x0) {
  TriangleMesh m;
  m.positions = {{x0, -0.5f, 1}, {x0 + 1, -0.5f, 1}, {x0 + 1, 0.5f, 1}, {x0, 0.5f, 1}};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

TEST(MovingMesh, TheRaysTimePicksWhereTheMeshIs) {
  Scene scene;
  // From x in [-2, -1] at time 0 to [1, 2] at time 1 (3 steps).
  const std::vector<TriangleMesh> steps = {Square(-2), Square(-0.5f), Square(1)};
  ASSERT_TRUE(bool(scene.AddMovingMesh(steps, "square")));
  ASSERT_TRUE(scene.Commit().ok());
  EXPECT_EQ(scene.TriangleCount(), 2u);
  // A ray up the z axis at x = 0 is under the square while its left edge
  // x0(t) = -2 + 3t is in [-1, 0]: t in [1/3, 2/3].
  for (float t : {0.0f, 0.2f, 0.3f, 0.36f, 0.5f, 0.64f, 0.7f, 1.0f}) {
    Ray r(Vec3(0, 0, 0), Vec3(0, 0, 1), 0, 10);
    r.time = t;
    const bool inside = t > 1.0f / 3 && t < 2.0f / 3;
    EXPECT_EQ(scene.Intersect(r).Valid(), inside) << "at time " << t;
    EXPECT_EQ(scene.Occluded(r), inside) << "at time " << t;
  }
}

TEST(MovingMesh, StepsOfDifferentSizesAreRefused) {
  Scene scene;
  std::vector<TriangleMesh> steps = {Square(0), Square(1)};
  steps[1].positions.pop_back();
  EXPECT_FALSE(bool(scene.AddMovingMesh(steps, "square")));
}

}  // namespace
}  // namespace shl
