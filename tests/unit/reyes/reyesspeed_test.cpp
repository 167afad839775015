// The hider's primitive flow (issue 12 "Speed and memory"): primitives are
// split once per frame and their pieces shared by the buckets they reach
// (renderer/reyes/splittree.h), so the splits, grids and image of a frame
// do not depend on the bucket size or the number of threads.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/reyestest.h"
#include "util/math.h"

namespace shl::reyes {
namespace {

struct Frame {
  FrameReport report;
  Image image;
};

// Renders rib (one frame) with `threads` workers and the given bucket
// size, keeping the frame's statistics.
Frame RenderWithStats(const std::string& rib, int threads, int bucket) {
  const std::string b = std::to_string(bucket);
  Frame f;
  const Rendered r =
      RenderRib("Option \"limits\" \"bucketsize\" [" + b + " " + b + "]\n" + rib, threads, nullptr, &f.report);
  EXPECT_EQ(r.error, "");
  f.image = r.image;
  return f;
}

// The thesis' sphere (listing 2.1) at 128x128 with the standard shaders.
const char* kSphere =
    "Format 128 128 1\nProjection \"perspective\" \"fov\" 30\nPixelSamples 2 2\n"
    "WorldBegin\nLightSource \"distantlight\" 1 \"from\" [0 0 0] \"to\" [0 0 1]\n"
    "Translate 0 0 5\nSurface \"matte\"\nSphere 1 -1 1 360\nWorldEnd\n";

void ExpectSameImage(const Image& a, const Image& b) {
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  for (size_t i = 0; i < a.pixels.size(); ++i) ASSERT_EQ(a.pixels[i], b.pixels[i]) << "value " << i;
}

TEST(ReyesSpeed, SplitsOncePerFrameWhateverTheBuckets) {
  // One bucket for the whole frame, then 8x8 buckets of 16 pixels: the
  // frame's split tree is the same, made once (before, each bucket split
  // the sphere again from its root: about 4x more splits here).
  const Frame one = RenderWithStats(kSphere, 1, 128);
  const Frame many = RenderWithStats(kSphere, 2, 16);
  EXPECT_GT(one.report.splits, 0);
  EXPECT_EQ(many.report.splits, one.report.splits);
  ExpectSameImage(one.image, many.image);
  // The disc covers pi r^2 pixels (r = 64 tan(asin 0.2) / tan 15 deg).
  const double r = 64 * std::tan(std::asin(0.2)) / std::tan(kPi / 12);
  EXPECT_NEAR(ChannelSum(one.image, 3), kPi * r * r, 0.003 * kPi * r * r);
}

TEST(ReyesSpeed, BlurredFramesDoNotDependOnThreadsOrBuckets) {
  // Motion blur, depth of field and a floor through the eye plane (eye
  // splits) with a displacement bound: pieces shared between buckets must
  // give the image that one bucket gives. (Before the split tree, pieces
  // reaching the eye plane were culled by each bucket's view pyramid, which
  // depth of field's blur goes beyond: the horizon lost pixels with small
  // buckets.)
  const std::string rib =
      "Format 64 40 1\nProjection \"perspective\" \"fov\" 60\nPixelSamples 2 2\nShutter 0 1\n"
      "DepthOfField 8 0.5 4\n"
      "WorldBegin\nLightSource \"distantlight\" 1 \"from\" [0 1 0] \"to\" [0 0 1]\n"
      "AttributeBegin\nTranslate 0 -1 0\nAttribute \"displacementbound\" \"float sphere\" [0.1]\n"
      "Surface \"matte\"\nPolygon \"P\" [-20 0 -20  20 0 -20  20 0 40  -20 0 40]\nAttributeEnd\n"
      "AttributeBegin\nMotionBegin [0 1]\nTranslate -0.5 0 4\nTranslate 0.5 0 4\nMotionEnd\n"
      "Surface \"plastic\"\nSphere 0.8 -0.8 0.8 360\nAttributeEnd\nWorldEnd\n";
  const Frame one = RenderWithStats(rib, 1, 128);
  const Frame many = RenderWithStats(rib, 2, 8);
  EXPECT_EQ(many.report.splits, one.report.splits);
  ExpectSameImage(one.image, many.image);
  EXPECT_GT(ChannelSum(one.image, 3), 0.5 * 64 * 40);  // the floor fills the lower half and more
}

}  // namespace
}  // namespace shl::reyes
