// perf22: the static hider samples only the samples some own pixel's filter
// weighs (the live region: the margin beyond it is skipped, also by
// occlusion culling and the filter), tests four samples at a time, and
// waits for split-tree nodes and shared grids without call_once. None of it
// may change the image: the image does not depend on the bucket size
// (samples are seeded per pixel, every pixel sums its samples in the same
// order), so a frame of one bucket, where every sample of the image is
// live, must equal the same frame cut into small buckets, where most of
// every margin is skipped, bit for bit, under each kind of filter and with
// sample counts on both paths (4 per pixel: four at a time; 9: one by one).
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/meshbake.h"
#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

std::string Scene(const std::string& filter, int samples, const std::string& buckets) {
  return "Format 48 40 1\nQuantize \"rgba\" 0 0 0 0\nPixelSamples " + std::to_string(samples) + " " +
         std::to_string(samples) + "\nPixelFilter " + filter + "\nOption \"limits\" \"bucketsize\" [" + buckets +
         "]\nProjection \"perspective\" \"fov\" 40\nWorldBegin\n"
         "LightSource \"distantlight\" 1 \"from\" [1 1 -1] \"to\" [0 0 0]\n"
         "AttributeBegin\nTranslate 0.3 0 4\nSurface \"matte\"\nSphere 1 -1 1 360\nAttributeEnd\n"
         // Behind the sphere, partly hidden by it: occlusion culling at work.
         "AttributeBegin\nColor [0.2 0.5 0.9]\nSurface \"matte\"\n"
         "Polygon \"P\" [-3 -2 7  3 -2 7  3 2 7  -3 2 7]\nAttributeEnd\nWorldEnd\n";
}

TEST(Perf22, SkippedMarginSamplesLeaveTheImageAsOneBucketMakesIt) {
  for (const std::string filter : {"\"gaussian\" 2 2", "\"box\" 1 1", "\"triangle\" 3 3", "\"catmull-rom\" 3 3",
                                   "\"sinc\" 4 4", "\"disk\" 2 2", "\"mitchell\" 4 4"})
    for (int samples : {2, 3}) {
      const Rendered whole = RenderRib(Scene(filter, samples, "64 64"));
      ASSERT_TRUE(whole.error.empty()) << whole.error;
      for (const std::string buckets : {"6 4", "5 7"}) {
        const Rendered cut = RenderRib(Scene(filter, samples, buckets), 2);
        ASSERT_TRUE(cut.error.empty()) << cut.error;
        ASSERT_EQ(cut.image.pixels.size(), whole.image.pixels.size());
        // Something is drawn, and the same floats everywhere.
        EXPECT_GT(Sum(whole.image, 3), 0.5 * 48 * 40) << filter;
        EXPECT_EQ(std::memcmp(cut.image.pixels.data(), whole.image.pixels.data(),
                              whole.image.pixels.size() * sizeof(float)),
                  0)
            << filter << ", " << samples << "x" << samples << " samples, buckets " << buckets;
      }
    }
}

// A filter narrower than a pixel still leaves a pixel's own samples live:
// its depth is taken from all of them (here the deepest of a plane at 5).
TEST(Perf22, NarrowFilterKeepsEveryOwnSampleForDepth) {
  const Rendered r = RenderRib(
      "Format 2 2 1\nPixelSamples 4 4\nPixelFilter \"box\" 0.5 0.5\n"
      "Hider \"hidden\" \"string depthfilter\" [\"max\"]\nQuantize \"z\" 0 0 0 0\n"
      "Display \"z.tif\" \"file\" \"z\"\nProjection \"perspective\" \"fov\" [40]\nWorldBegin\n"
      "Surface \"constant\"\nPolygon \"P\" [-10 -10 5  10 -10 5  10 10 5  -10 10 5]\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) EXPECT_FLOAT_EQ(r.image.At(x, y)[0], 5.f) << x << "," << y;
}

// Under Hider "null" nothing is sampled, so no piece is culled for reaching
// only samples no filter weighs: a sliver in the margin of a wide filter
// (raster x -1.9 to -1.6 under a gaussian 2.5) is shaded for its bake.
TEST(Perf22, NullHiderShadesPiecesInTheMargin) {
  const std::string rib =
      "Format 16 16 1\nPixelFilter \"gaussian\" 2.5 2.5\nHider \"null\"\nDisplay \"null\" \"null\" \"rgba\"\n"
      "Projection \"orthographic\"\nScreenWindow -8 8 -8 8\nWorldBegin\nTranslate 0 0 5\nSurface \"matte\"\n"
      "Polygon \"P\" [-9.9 -7 0  -9.6 -7 0  -9.6 7 0  -9.9 7 0]\nWorldEnd\n";
  EXPECT_GE(RenderForReport(rib).grids, 1);
}

}  // namespace
}  // namespace shl::reyes
