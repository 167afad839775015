// gather()'s occlusion streams made in the trace space (raytracing.cpp,
// RayScene::OccludedInTraceSpace): under a camera tilted against the
// world's axes, the rays still hit what the camera-space rays would, and
// "ray:direction" comes back in camera space ("current"), not in the
// trace space the rays were turned into.
#include <cmath>
#include <fstream>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/raytest.h"
#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

// A ground square under a disk of radius 1 at height 0.8 (world z up), seen
// by a camera tilted by 60 degrees and turned by 25 about the world's z
// (the disk black, so that only the ground's shader colours the image).
// The ground's shader gathers 1024 uniform rays over the hemisphere around
// the world's up (in "current" space) with only "ray:direction" asked for:
//   Ci.r  the fraction of rays that hit the disk
//   Ci.g  the mean cosine to up of the missing rays' directions
//   Ci.b  how many directions leave the hemisphere around up (0)
Rendered RenderUnderTheDisk() {
  std::ofstream(TestDir() + "gathertilt.sl")
      << "surface gathertilt() {\n"
         "  normal up = normalize(ntransform(\"world\", \"current\", normal(0, 0, 1)));\n"
         "  vector d = 0;\n"
         "  float hits = 0, misses = 0, cosines = 0, outside = 0;\n"
         "  gather(\"illuminance\", P, up, PI / 2, 1024, \"distribution\", \"uniform\", \"bias\", 0.01,\n"
         "         \"ray:direction\", d) {\n"
         "    hits += 1;\n"
         "  } else {\n"
         "    misses += 1;\n"
         "    cosines += normalize(d) . up;\n"
         "    outside += normalize(d) . up < -1e-5 ? 1 : 0;\n"
         "  }\n"
         "  Ci = color(hits / 1024, cosines / max(misses, 1), outside); Oi = 1;\n"
         "}\n";
  return RenderRib(raytest::TiltedGroundUnderDisk("gathertilt", "Color [0 0 0]\nSurface \"constant\"\n"));
}

TEST(GatherTraceSpace, ATiltedCamerasGatherHitsTheDiskAboveAndReturnsCameraSpaceDirections) {
  const Rendered r = RenderUnderTheDisk();
  ASSERT_EQ(r.error, "");
  // The ray tracer's disk is a 24-gon (kTraceCells segments round): uniform
  // directions hit it with the probability 1 - cos of the half-angle of the
  // disk of its area, and the misses' cosines are uniform on [0, that cos],
  // averaging half of it.
  const double area = 24 / 2.0 * std::sin(2 * std::numbers::pi / 24);
  const double radius = std::sqrt(area / std::numbers::pi);
  const double cosEdge = 0.8 / std::sqrt(0.64 + radius * radius);
  const float* centre = r.image.At(16, 16);  // the ground's centre
  EXPECT_NEAR(centre[0], 1 - cosEdge, 0.01);
  EXPECT_NEAR(centre[1], cosEdge / 2, 0.01);
  // Every pixel's directions stay in the hemisphere around camera-space up
  // (trace-space directions would leave it: the camera is tilted by 60
  // degrees).
  double outside = 0;
  for (int y = 0; y < r.image.height; ++y)
    for (int x = 0; x < r.image.width; ++x) outside += r.image.At(x, y)[2];
  EXPECT_EQ(outside, 0);
}

}  // namespace
}  // namespace shl::reyes
