// Dice rates per piece (renderer/reyes/stitch.h): pieces of one surface
// dice at rates of their own and their shared edges stay closed. A white
// surface over a black background: wherever every ray of a pixel (and of
// its neighbours) hits the surface, no sample may see the background,
// however differently the pieces on either side of an edge dice.
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "renderer/reyes/displacement.h"
#include "renderer/reyes/quadric.h"
#include "renderer/reyes/splittree.h"
#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

constexpr int kRes = 160;
constexpr double kFov = 90;  // strong perspective: neighbouring pieces differ in size on screen

// The camera-space ray direction through raster (x, y) (z = 1).
DVec3 RayThrough(double x, double y) {
  const double f = std::tan(kFov * kPi / 360);  // screen half-width at z = 1
  return {(2 * x / kRes - 1) * f, (1 - 2 * y / kRes) * f, 1};
}

// Does the ray from the eye along d hit the sphere of radius r at centre c?
bool HitsSphere(const DVec3& d, const DVec3& c, double r) {
  const double t = glm::dot(c, d) / glm::dot(d, d);
  return glm::length(c - t * d) < r;
}

// Does it hit the floor y = -1 with x in [-x, x] and z in [z0, z1]? (The
// curved floor, kFloor, rises above it inside and meets it at its edges.)
bool HitsFloor(const DVec3& d, double halfWidth, double z0, double z1) {
  if (d.y >= 0) return false;
  const double t = -1 / d.y;
  return std::abs(t * d.x) < halfWidth && t > z0 && t < z1;
}

// Pixels inside the surface by a margin (every ray through the 3x3 block of
// pixels around it hits) and, of those, the ones whose alpha is short of 1.
struct Interior {
  int pixels = 0, open = 0;
};
template <class Hits>
Interior CheckInterior(const Image& img, Hits hits) {
  Interior r;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      bool inside = true;
      for (int k = 0; k < 16 && inside; ++k) inside = hits(RayThrough(x - 1 + 3.0 * (k % 4) / 3, y - 1 + 3.0 * (k / 4) / 3));
      if (!inside) continue;
      ++r.pixels;
      if (img.At(x, y)[3] < 1 - 1e-6) ++r.open;
    }
  return r;
}

std::string Frame(const std::string& world, const std::string& options = "") {
  return "Format " + std::to_string(kRes) + " " + std::to_string(kRes) +
         " 1\nProjection \"perspective\" \"fov\" 90\nPixelSamples 8 8\nPixelFilter \"box\" 1 1\n"
         // Micropolygons 4 pixels a side, so that a crack between a fine
         // edge and a coarse one is wide enough for samples to fall in.
         "ShadingRate 16\n" +
         options + "Display \"out\" \"file\" \"rgba\"\nWorldBegin\nSurface \"constant\"\nColor 1 1 1\n" +
         world + "WorldEnd\n";
}

// An outward displacement that depends on the point alone: the same at a
// shared edge vertex on both sides.
void WriteBumps() {
  std::ofstream(TestDir() + "bumps.sl") << "displacement bumps(float amount = 0.1; float freq = 6) {\n"
                                           "  P += normalize(N) * amount * noise(transform(\"object\", P) * freq);\n"
                                           "  N = calculatenormal(P);\n}\n";
}

const DVec3 kCentre(0.3, -0.2, 1.35);
const std::string kSphere = "TransformBegin\nTranslate 0.3 -0.2 1.35\nRotate 70 1 1 0\nSphere 1 -1 1 360\nTransformEnd\n";
// A bicubic floor whose inner control points rise: curved across both
// directions, seen from just above it.
std::string CurvedFloor() {
  std::string p;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const bool inner = i % 3 != 0 && j % 3 != 0;
      p += std::to_string(-50 + 100 * i / 3.0) + " " + (inner ? "-0.3" : "-1") + " " + std::to_string(0.2 + 59.8 * j / 3.0) + " ";
    }
  return "Basis \"bezier\" 3 \"bezier\" 3\nPatch \"bicubic\" \"P\" [" + p + "]\n";
}
const std::string kFloor = CurvedFloor();

TEST(DiceRate, APerspectiveSphereHasNoCracks) {
  FrameReport report;
  // Micropolygons 10 pixels a side in grids of 4 x 4: many small pieces,
  // whose chords bend away from each other by a good part of a pixel.
  const Rendered r = RenderRib(Frame("ShadingRate 100\n" + kSphere, "Option \"limits\" \"gridsize\" [16]\n"), 0, nullptr, &report);
  ASSERT_EQ(r.error, "");
  const Interior in = CheckInterior(r.image, [](const DVec3& d) { return HitsSphere(d, kCentre, 1); });
  EXPECT_GT(in.pixels, kRes * kRes / 3);
  EXPECT_EQ(in.open, 0) << "of " << in.pixels << " interior pixels";
  EXPECT_GT(report.grids, 20);  // many pieces, of different sizes
}

TEST(DiceRate, APerspectiveFloorHasNoCracks) {
  const Rendered r = RenderRib(Frame(kFloor));
  ASSERT_EQ(r.error, "");
  const Interior in = CheckInterior(r.image, [](const DVec3& d) { return HitsFloor(d, 50, 0.2, 60); });
  EXPECT_GT(in.pixels, kRes * kRes / 4);
  EXPECT_EQ(in.open, 0) << "of " << in.pixels << " interior pixels";
}

TEST(DiceRate, DisplacedPiecesHaveNoCracks) {
  WriteBumps();
  const std::string displaced = "Attribute \"displacementbound\" \"sphere\" [0.1]\nDisplacement \"bumps\"\n";
  for (const std::string& shape : {kSphere, kFloor}) {
    const Rendered r = RenderRib(Frame(displaced + shape));
    ASSERT_EQ(r.error, "");
    // The bumps only move outward (noise is in [0, 1]), so what the
    // undisplaced surface covers stays covered.
    const Interior in = CheckInterior(r.image, [&](const DVec3& d) {
      return shape == kSphere ? HitsSphere(d, kCentre, 1) : HitsFloor(d, 50, 0.2, 60);
    });
    EXPECT_GT(in.pixels, kRes * kRes / 4);
    EXPECT_EQ(in.open, 0) << "of " << in.pixels << " interior pixels";
  }
}

TEST(DiceRate, StitchedImagesDoNotDependOnThreads) {
  WriteBumps();
  const std::string scene = Frame("Attribute \"displacementbound\" \"sphere\" [0.1]\nDisplacement \"bumps\"\n" + kSphere + kFloor);
  const Rendered one = RenderRib(scene, 1), two = RenderRib(scene, 2);
  ASSERT_EQ(one.error, "");
  ASSERT_EQ(two.error, "");
  ASSERT_EQ(one.image.pixels.size(), two.image.pixels.size());
  for (size_t i = 0; i < one.image.pixels.size(); ++i) ASSERT_EQ(one.image.pixels[i], two.image.pixels[i]) << "value " << i;
}

// Listing 2.1's sphere at 512x512 covers about 115k pixels (Aqsis 1.8.4
// shades 173k micropolygons for it); one rate at its densest place shaded
// 542k.
TEST(DiceRate, RatesFollowEachPiecesOwnSize) {
  FrameReport report;
  const std::string rib =
      "Format 512 512 1\nProjection \"perspective\" \"fov\" 30\nDisplay \"out\" \"file\" \"rgba\"\nWorldBegin\n"
      "Surface \"constant\"\nTranslate 0 0 5\nSphere 1 -1 1 360\nWorldEnd\n";
  const Rendered r = RenderRib(rib, 0, nullptr, &report);
  ASSERT_EQ(r.error, "");
  const double covered = ChannelSum(r.image, 3);
  EXPECT_GT(covered, 110000);
  EXPECT_LT(double(report.micropolygons), 2.5 * covered);
}

// The hider stops a bucket's walk down a tree at its limit on pieces
// (kMaxPiecesPerBucket) and drops what is on its stack: a dropped piece
// that nobody decided yet leaves that bucket out of its kept list, so its
// own pieces wait for no visit of the bucket and go with their last one.
TEST(DiceRate, DroppedPiecesWaitForNoVisitOfTheBucketThatDroppedThem) {
  Options o;
  o.xRes = o.yRes = 64;
  o.perspective = true;
  const Camera cam(o);
  BucketLayout layout;
  layout.nbx = layout.nby = 1;
  layout.own = layout.samples = {Rect{0, 0, 64, 64}};
  // Two buckets over the same pixels.
  layout.own.push_back(layout.own[0]), layout.samples.push_back(layout.samples[0]);
  RenderStats stats;
  const SplitTree tree(o, cam, layout, stats);
  Quadric sphere;
  sphere.attributes = std::make_shared<Attributes>();
  sphere.cameraFromObject = Xform::Translate(0, 0, 3);
  ASSERT_TRUE(sphere.SetDiceRate(cam, 0.1, 16));  // tiny micropolygons in small grids: it splits
  auto root = SplitTree::Root(sphere, DisplacedBound(sphere), {0, 1});
  tree.Expand(*root);
  ASSERT_EQ(root->kind, SplitNode::Kind::Split);
  ASSERT_EQ(root->Users(), 2);
  std::vector<std::weak_ptr<SplitNode>> pieces;
  for (const auto& child : root->children) pieces.push_back(child);
  // Bucket 0 drops the pieces before anyone decided them; bucket 1 walks them.
  std::vector<std::shared_ptr<SplitNode>> children = root->children;
  SplitTree::Visited(*root), SplitTree::Visited(*root);
  for (const auto& child : children) {
    EXPECT_TRUE(SplitTree::Drop(*child, 0));
    SplitTree::Visited(*child);
  }
  for (const auto& child : children) {
    tree.Expand(*child);
    EXPECT_FALSE(child->KeptIn(0));
    EXPECT_TRUE(child->KeptIn(1));
    EXPECT_FALSE(SplitTree::Drop(*child, 1));  // decided: too late to leave it out
    for (const auto& grandchild : child->children) EXPECT_EQ(grandchild->remaining.load(), 1);
    SplitTree::Visited(*child);
    EXPECT_EQ(child->prim, nullptr);  // freed after bucket 1, its last visitor
  }
  children.clear();
  for (const auto& piece : pieces) EXPECT_TRUE(piece.expired());
}

}  // namespace
}  // namespace shl::reyes
