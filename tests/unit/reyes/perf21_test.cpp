// perf21: the speed-ups of issue 12's listing 2.1 must not change what is
// computed. The hider's filter scatters samples into pixel sums with a
// separable filter's per-axis factors (filtertable.h Factor/Combine); the
// stitch keeps each shared line's halvings as they are decided
// (stitch.h PieceRates::walks). Each is checked against what it replaced:
// a fresh walk, a brute-force gather (the factors against the table's
// weights: quadric_test.cpp's FilterTables).
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/reyes/filtertable.h"
#include "renderer/reyes/quadric.h"
#include "renderer/reyes/stitch.h"
#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

Camera PerspectiveCamera() {
  Options o;
  o.xRes = o.yRes = 256;
  o.perspective = true;
  return Camera(o);
}

// A unit sphere 5 units in front of the eye with rates for its whole surface.
std::shared_ptr<Quadric> Sphere(const Camera& camera) {
  auto s = std::make_shared<Quadric>();
  s->attributes = std::make_shared<Attributes>();
  s->cameraFromObject = Xform::Translate(0, 0, 5);
  s->pieceRates = MakePieceRates(*s, camera, 1, 256);
  return s;
}

TEST(Perf21StitchWalks, KeptHalvingsAnswerEveryQueryAsAFreshWalk) {
  const Camera camera = PerspectiveCamera();
  const auto kept = Sphere(camera);
  // Queries in an order a split tree may ask them: parts of lines first,
  // the same parts again, then the whole lines; along u and along v.
  struct Query {
    bool alongU;
    double at, lo, hi;
  };
  std::vector<Query> queries;
  for (double at : {0.5, 0.25, 0.375})
    for (bool alongU : {true, false})
      for (auto [lo, hi] : {std::pair{0.25, 0.5}, {0.5, 0.5625}, {0.0, 1.0}, {0.25, 0.5}, {0.125, 0.75}})
        queries.push_back({alongU, at, lo, hi});
  size_t total = 0;
  for (const Query& q : queries) {
    std::vector<std::pair<double, double>> got, expect;
    EdgeSegments(*kept, *kept->pieceRates, q.alongU, q.at, q.lo, q.hi, got);
    const auto fresh = Sphere(camera);  // nothing kept: the walk from the line's ends
    EdgeSegments(*fresh, *fresh->pieceRates, q.alongU, q.at, q.lo, q.hi, expect);
    ASSERT_FALSE(expect.empty());
    EXPECT_EQ(got, expect) << (q.alongU ? "along u" : "along v") << " at " << q.at << " over " << q.lo << ".."
                           << q.hi;
    // The segments overlap the range and join end to end.
    for (size_t k = 0; k < got.size(); ++k) {
      EXPECT_TRUE(got[k].second > q.lo && got[k].first < q.hi);
      if (k > 0) {
        EXPECT_EQ(got[k].first, got[k - 1].second);
      }
    }
    total += got.size();
  }
  EXPECT_GT(total, 200u);  // lines long on screen: many segments
}

// The filtered image is the weighted mean of the samples of the pixels
// around each pixel: with one sample per pixel at its centre (jitter 0),
// the box filter of width 1 gives the samples themselves, and a gather
// over them with the filter's weights gives what the filter must.
std::string Scene(const std::string& filter, const std::string& display) {
  return "Display \"x.tif\" \"file\" \"" + display + "\"\n" + filter +
         "\nQuantize \"rgba\" 0 0 0 0\nFormat 40 32 1\nPixelSamples 1 1\nHider \"hidden\" \"jitter\" [0]\nProjection \"perspective\" \"fov\" 30\n"
         "WorldBegin\nLightSource \"distantlight\" 1 \"from\" [1 1 -1] \"to\" [0 0 0]\nTranslate 0 0 5\n"
         "Surface \"plastic\"\nSphere 1 -1 1 360\nTranslate 0.5 0.3 -1\nColor [1 0.2 0.1]\nOpacity [0.5 0.5 0.5]\n"
         "Sphere 0.5 -0.5 0.5 360\nWorldEnd\n";
}

TEST(Perf21Filter, PixelsAreTheGatherOfTheirNeighboursSamples) {
  const Rendered samples = RenderRib(Scene("PixelFilter \"box\" 1 1", "rgba"));
  ASSERT_TRUE(samples.error.empty()) << samples.error;
  const Image& s = samples.image;
  struct Case {
    const char* name;
    float wx, wy;
  };
  for (const auto& [name, wx, wy] : std::vector<Case>{
           {"gaussian", 2, 2}, {"gaussian", 3, 1.5f}, {"catmull-rom", 3, 3}, {"separable-catmull-rom", 4, 4}, {"sinc", 4, 3}}) {
    const std::string filter = std::string("PixelFilter \"") + name + "\" " + std::to_string(wx) + " " + std::to_string(wy);
    const Rendered r = RenderRib(Scene(filter, "rgba"));
    ASSERT_TRUE(r.error.empty()) << r.error;
    PixelFilter f;
    f.name = name, f.func = FindFilter(name), f.xWidth = wx, f.yWidth = wy;
    const FilterTable weight(f);
    const int mx = int(std::ceil(wx * 0.5f)), my = int(std::ceil(wy * 0.5f));
    double worst = 0, covered = 0;
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x) {
        double sum[4] = {0, 0, 0, 0}, wsum = 0;
        for (int py = y - my; py <= y + my; ++py)
          for (int px = x - mx; px <= x + mx; ++px) {
            // Outside the image the samples see nothing (the sphere is inside it).
            const float w = weight(float(px - x), float(py - y));
            wsum += w;
            if (px < 0 || py < 0 || px >= s.width || py >= s.height) continue;
            for (int k = 0; k < 4; ++k) sum[k] += double(w) * s.At(px, py)[k];
          }
        for (int k = 0; k < 4; ++k) worst = std::max(worst, std::abs(sum[k] / wsum - r.image.At(x, y)[k]));
        covered += r.image.At(x, y)[3];
      }
    EXPECT_LT(worst, 1e-5) << name;
    EXPECT_GT(covered, 100) << name;  // the spheres cover a good part of the image
  }
}

// Buckets where nothing is drawn are left as the frame starts (filters
// without negative weights): +0 colour and alpha, as filtering their empty
// samples gives, next to buckets that filter the sphere's edge.
TEST(Perf21Filter, BlankBucketsArePositiveZero) {
  const std::string rib =
      "Display \"x.tif\" \"file\" \"rgba\"\nQuantize \"rgba\" 0 0 0 0\nFormat 96 32 1\n"
      "Projection \"perspective\" \"fov\" 30\nWorldBegin\nTranslate -1.2 0 5\nSurface \"constant\"\n"
      "Sphere 0.5 -0.5 0.5 360\nWorldEnd\n";
  for (const char* filter : {"", "PixelFilter \"box\" 1 1\n", "PixelFilter \"triangle\" 3 3\n"}) {
    const Rendered r = RenderRib(filter + rib);
    ASSERT_TRUE(r.error.empty()) << r.error;
    int blank = 0;
    for (int y = 0; y < r.image.height; ++y)
      for (int x = 48; x < r.image.width; ++x)  // the right half: no primitive reaches its buckets
        for (int k = 0; k < 4; ++k) {
          const float v = r.image.At(x, y)[k];
          EXPECT_TRUE(v == 0 && !std::signbit(v)) << x << "," << y << " channel " << k << ": " << v;
          blank += v == 0;
        }
    EXPECT_EQ(blank, 48 * 32 * 4);
    EXPECT_GT(Sum(r.image, 3), 50) << filter;  // the sphere on the left (about 110 pixels)
  }
}

TEST(Perf21Filter, ImagesAndOutputVariablesAreTheSameForAnyThreads) {
  for (const char* filter : {"PixelFilter \"gaussian\" 2 2", "PixelFilter \"catmull-rom\" 3 3"}) {
    const std::string rib = Scene(std::string(filter) + "\nPixelSamples 3 2\nHider \"hidden\" \"jitter\" [1]", "rgba");
    const Rendered one = RenderRib(rib, 1), two = RenderRib(rib, 2);
    ASSERT_TRUE(one.error.empty() && two.error.empty()) << one.error << two.error;
    ASSERT_EQ(one.image.pixels.size(), two.image.pixels.size());
    EXPECT_EQ(std::memcmp(one.image.pixels.data(), two.image.pixels.data(), one.image.pixels.size() * sizeof(float)), 0)
        << filter;
    EXPECT_GT(Sum(one.image, 3), 100) << filter;
  }
}

}  // namespace
}  // namespace shl::reyes
