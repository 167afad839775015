// RIB as Aqsis' examples write it (issue 12: scenes written for other
// renderers render as there). Each test is one thing scripts/compare-aqsis
// found different, reduced to a frame whose pixels are known.
#include <array>

#include <gtest/gtest.h>

#include "renderer/reyes/levelofdetail.h"

#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

// A 16x16 unquantized frame, a box filter and samples at the strata centres,
// looking at a unit sphere 5 units away that fills the centre pixels.
const char* kCamera = "Format 16 16 1\nQuantize \"rgba\" 0 0 0 0\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\n"
                      "Hider \"hidden\" \"jitter\" 0\nProjection \"perspective\" \"fov\" 30\nTranslate 0 0 5\n";
const char* kMatteSphere = "Surface \"matte\"\nSphere 1 -1 1 360\n";

float CentreRed(const Rendered& r) { return r.image.At(8, 8)[0]; }

// Aqsis' features/archives/bike.rib and the blobby/prman files declare their
// lights between FrameBegin (or the camera) and WorldBegin; Aqsis lights the
// world with them. matte under an ambient light of 0.5 is 0.5 everywhere.
TEST(Sweep, LightsDeclaredBeforeWorldBeginLightTheWorld) {
  Rendered r = RenderRib(std::string(kCamera) + "FrameBegin 1\nLightSource \"ambientlight\" 1 \"intensity\" [0.5]\n"
                         "WorldBegin\n" + kMatteSphere + "WorldEnd\nFrameEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_NEAR(CentreRed(r), 0.5f, 1e-5f);
  EXPECT_NEAR(r.image.At(0, 0)[3], 0.0f, 1e-6f);  // the sphere does not reach the corner

  // Its handle works in the world: Illuminate turns it off there.
  Rendered off = RenderRib(std::string(kCamera) + "LightSource \"ambientlight\" 7 \"intensity\" [0.5]\n"
                           "WorldBegin\nIlluminate 7 0\n" + kMatteSphere + "WorldEnd\n");
  ASSERT_TRUE(off.error.empty()) << off.error;
  EXPECT_NEAR(CentreRed(off), 0.0f, 1e-6f);
  EXPECT_NEAR(off.image.At(8, 8)[3], 1.0f, 1e-6f);
}

// A light declared before the world lights every world of its frame; a
// light declared inside a world ends with it, and one declared inside a
// frame ends with the frame.
TEST(Sweep, LightsOfAWorldEndWithItAndThoseBeforeItWithTheFrame) {
  const std::string world = std::string("WorldBegin\n") + kMatteSphere + "WorldEnd\n";
  // Frame 2 (read back) has only frame 1's light left: none, since frame 1's
  // pre-world light ended with frame 1, and the world light ended with its world.
  Rendered r = RenderRib(std::string(kCamera) + "FrameBegin 1\nLightSource \"ambientlight\" 1 \"intensity\" [0.25]\n" +
                         "WorldBegin\nLightSource \"ambientlight\" 2 \"intensity\" [0.5]\n" + kMatteSphere +
                         "WorldEnd\nFrameEnd\nFrameBegin 2\n" + world + "FrameEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_NEAR(CentreRed(r), 0.0f, 1e-6f);

  // Two worlds in one frame: the pre-world light lights both, the first
  // world's own light only the first.
  Rendered two = RenderRib(std::string(kCamera) + "FrameBegin 1\nLightSource \"ambientlight\" 1 \"intensity\" [0.25]\n" +
                           "WorldBegin\nLightSource \"ambientlight\" 2 \"intensity\" [0.5]\n" + kMatteSphere +
                           "WorldEnd\n" + world + "FrameEnd\n");
  ASSERT_TRUE(two.error.empty()) << two.error;
  EXPECT_NEAR(CentreRed(two), 0.25f, 1e-5f);
}

// Aqsis' features/blobby/air/blobplane.rib adds a dynamic blob op (AIR's
// opcode 9000, a plugin "dbo_plane") to five ellipsoids; Aqsis, without the
// plugin, renders the ellipsoids. So does shrender: the 9000 leaf adds a
// field of 0, and the image is the one without it (a sphere of radius 1 in a
// 4-unit orthographic window over 32 pixels: pi 8^2 pixels covered).
TEST(Sweep, DynamicBlobOpsAddNothingAndTheRestRenders) {
  const std::string frame = std::string(kCamera) + "Format 32 32 1\nProjection \"orthographic\"\nScreenWindow -2 2 -2 2\n"
                            "WorldBegin\nSurface \"constant\"\n";
  const std::string ellipsoid = "2 0 0 0  0 2 0 0  0 0 2 0  0 0 0 1 ";
  Rendered alone = RenderRib(frame + "Blobby 1 [1001 0] [" + ellipsoid + "] [\"\"]\nWorldEnd\n");
  Rendered withPlugin = RenderRib(frame + "Blobby 2 [1001 0 9000 4 0 16 1 32 0 2 0 1] [" + ellipsoid +
                                  "10 0 0 0  0 3 0 0  0 0 1 0  0 0 0 1  2] [\"dbo_plane\"]\nWorldEnd\n");
  ASSERT_TRUE(alone.error.empty()) << alone.error;
  ASSERT_TRUE(withPlugin.error.empty()) << withPlugin.error;
  const double covered = ChannelSum(withPlugin.image, 3);
  EXPECT_NEAR(covered, kPi * 64, 0.02 * kPi * 64);
  EXPECT_EQ(covered, ChannelSum(alone.image, 3));
  // Operand counts that run past the code are refused (the Blobby is skipped).
  Rendered bad = RenderRib(frame + "Blobby 1 [9000 7 0] [" + ellipsoid + "] [\"p\"]\nWorldEnd\n");
  ASSERT_TRUE(bad.error.empty()) << bad.error;
  EXPECT_EQ(ChannelSum(bad.image, 3), 0.0);
}

// Aqsis' features/levelofdetail/detail.rib: three coincident spheres, blue,
// green and red, for DetailRange [0 0 20 30], [20 30 500 600] and
// [500 600 1e38 1e38] under one Detail bound; which one shows depends on the
// bound's raster area (RISpec 4.1.5). Here the unit cube around a unit
// sphere 5 units away spans 2 * 3.732 / 4 of the 2-unit screen at its near
// face (fov 30), 14.9 pixels of 16: about 223 square pixels.
std::string DetailSpheres(const std::string& bound) {
  std::string rib = "AttributeBegin\nSurface \"constant\"\nDetail [" + bound + "]\n";
  rib += "DetailRange [0 0 20 30]\nColor [0 0 1]\nSphere 1 -1 1 360\n";
  rib += "DetailRange [20 30 500 600]\nColor [0 1 0]\nSphere 1 -1 1 360\n";
  rib += "DetailRange [500 600 1e38 1e38]\nColor [1 0 0]\nSphere 1 -1 1 360\nAttributeEnd\n";
  return rib;
}

TEST(Sweep, DetailRangeDrawsTheRepresentationOfTheBoundsRasterArea) {
  auto centre = [](const std::string& rib) {
    Rendered r = RenderRib(std::string(kCamera) + rib);
    EXPECT_TRUE(r.error.empty()) << r.error;
    const float* c = r.image.At(8, 8);
    return std::array<float, 3>{c[0], c[1], c[2]};
  };
  using C = std::array<float, 3>;
  EXPECT_EQ(centre("WorldBegin\n" + DetailSpheres("-1 1 -1 1 -1 1") + "WorldEnd\n"), (C{0, 1, 0}));  // 223 px
  // A bound of 3 units (its near face at depth 2 fills the view): red.
  EXPECT_EQ(centre("WorldBegin\n" + DetailSpheres("-3 3 -3 3 -3 3") + "WorldEnd\n"), (C{1, 0, 0}));
  // RelativeDetail scales the area: 223 / 100 is below 20, blue.
  EXPECT_EQ(centre("RelativeDetail 0.01\nWorldBegin\n" + DetailSpheres("-1 1 -1 1 -1 1") + "WorldEnd\n"), (C{0, 0, 1}));
  // Without Detail every representation is drawn (the first, coincident, shows).
  EXPECT_EQ(centre("WorldBegin\nSurface \"constant\"\nColor [0 0 1]\nSphere 1 -1 1 360\nWorldEnd\n"), (C{0, 0, 1}));
}

// The switch in a transition is at its middle: 25 square pixels for [20 30].
TEST(Sweep, DetailRangesThatMeetDrawExactlyOneRepresentation) {
  const float low[4] = {0, 0, 20, 30}, mid[4] = {20, 30, 500, 600}, high[4] = {500, 600, 1e38f, 1e38f};
  for (double area : {0.0, 10.0, 20.0, 24.9, 25.0, 29.0, 300.0, 549.0, 550.0, 1e6, 1e300}) {
    const int drawn = DetailRangeVisible(area, low) + DetailRangeVisible(area, mid) + DetailRangeVisible(area, high);
    EXPECT_EQ(drawn, 1) << area;
  }
  EXPECT_TRUE(DetailRangeVisible(24.9, low));
  EXPECT_TRUE(DetailRangeVisible(25.0, mid));
  EXPECT_TRUE(DetailRangeVisible(549.0, mid));
  EXPECT_TRUE(DetailRangeVisible(550.0, high));
  // Hard limits (no transition): visible from lowertransition, below uppertransition.
  const float hard[4] = {10, 10, 50, 50};
  EXPECT_FALSE(DetailRangeVisible(9.9, hard));
  EXPECT_TRUE(DetailRangeVisible(10, hard));
  EXPECT_FALSE(DetailRangeVisible(50, hard));
}

}  // namespace
}  // namespace shl::reyes
