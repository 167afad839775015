// Stitched edges of moving surfaces (stitch.h, motion.h): a piece moves the
// vertices of its shared sides onto the edge polylines in every motion key,
// and a polyline segment longer than the piece has ends the piece does not
// hold. Those ends must be the surface's points at that key: taken from the
// shutter-open surface, the piece's edge stays behind at later times while
// its neighbour moves on (a crack that opens over the shutter).
#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/reyes/grid.h"
#include "renderer/reyes/motion.h"
#include "renderer/reyes/quadric.h"
#include "renderer/reyes/stitch.h"

namespace shl::reyes {
namespace {

const DVec3 kCentre(0, 0, 5);

Camera PerspectiveCamera() {
  Options o;
  o.xRes = o.yRes = 256;
  o.perspective = true;
  return Camera(o);
}

// A unit sphere at kCentre with rates for its whole surface, and a piece of
// it far narrower in u than a polyline segment along its sides at v = 1/2
// and v = 3/4 (both shared: inside the range), so both ends of the
// segment lie outside the piece.
struct NarrowPiece {
  Camera camera = PerspectiveCamera();
  std::shared_ptr<Quadric> whole = std::make_shared<Quadric>();
  std::unique_ptr<ParametricSurface> piece;

  explicit NarrowPiece(std::shared_ptr<const MotionKeys> motion) {
    whole->attributes = std::make_shared<Attributes>();
    whole->cameraFromObject = Xform::Translate(kCentre.x, kCentre.y, kCentre.z);
    whole->motion = std::move(motion);
    whole->pieceRates = MakePieceRates(*whole, camera, 4, 256);
    piece = whole->Clone();
    piece->u0 = 0.25 + 1.0 / 4096, piece->u1 = 0.25 + 3.0 / 4096, piece->v0 = 0.5, piece->v1 = 0.75;
  }

  // The grid of the piece, 5 x 5 vertices, with its motion keys, stitched.
  Grid DiceAndStitch() const {
    Grid g;
    piece->Dice(5, 5, camera, g);
    DiceMotion(*piece, 5, 5, g);
    piece->Stitch(g);
    return g;
  }
};

// The precondition of the tests: a segment along the piece's v = v0 side
// reaches beyond the piece on both ends, and the stitch moves its middle
// vertices (onto the chord, off the sphere).
void ExpectSegmentBeyondThePiece(const NarrowPiece& n) {
  std::vector<std::pair<double, double>> segs;
  EdgeSegments(*n.piece, *n.whole->pieceRates, true, n.piece->v0, n.piece->u0, n.piece->u1, segs);
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_LT(segs[0].first, n.piece->u0);
  EXPECT_GT(segs[0].second, n.piece->u1);
  Grid unstitched;
  n.piece->Dice(5, 5, n.camera, unstitched);
  const Grid g = n.DiceAndStitch();
  double moved = 0;
  for (size_t i = 0; i < g.P.size(); ++i) moved = std::max(moved, double(std::abs(g.P[i] - unstitched.P[i])));
  EXPECT_GT(moved, 1e-6);
}

DVec3 PointOf(const std::vector<float>& P, int i) { return DVec3(P[size_t(i) * 3], P[size_t(i) * 3 + 1], P[size_t(i) * 3 + 2]); }

TEST(StitchMotion, ATranslatedPieceMovesEveryEdgeVertexByTheTranslation) {
  auto motion = std::make_shared<MotionKeys>();
  const DVec3 move(0.3, -0.2, 0.5);
  motion->times = {0, 1};
  motion->moved = {Xform(), Xform::Translate(move.x, move.y, move.z)};
  const NarrowPiece n(motion);
  ExpectSegmentBeyondThePiece(n);
  const Grid g = n.DiceAndStitch();
  ASSERT_EQ(g.motionP.size(), 1u);
  for (int i = 0; i < g.Size(); ++i) {
    const DVec3 d = PointOf(g.motionP[0], i) - PointOf(g.P, i);
    EXPECT_NEAR(glm::length(d - move), 0, 1e-5) << "vertex " << i % g.nu << ", " << i / g.nu;
  }
}

TEST(StitchMotion, ADeformedPieceMeetsTheSurfaceOfItsKey) {
  // Deformation: the sphere of radius 2 at time 1 (the same parameters
  // twice as far from the centre), so every stitched point of key 1, chords
  // included, is its key-0 point scaled by 2 about the centre.
  auto motion = std::make_shared<MotionKeys>();
  motion->times = {0, 1};
  motion->moved = {Xform(), Xform()};
  auto grown = std::make_shared<Quadric>();
  grown->a = 2, grown->b = -2, grown->c = 2;
  grown->cameraFromObject = Xform::Translate(kCentre.x, kCentre.y, kCentre.z);
  motion->shapes = {nullptr, grown};
  const NarrowPiece n(motion);
  ExpectSegmentBeyondThePiece(n);
  const Grid g = n.DiceAndStitch();
  ASSERT_EQ(g.motionP.size(), 1u);
  for (int i = 0; i < g.Size(); ++i) {
    const DVec3 expected = kCentre + 2.0 * (PointOf(g.P, i) - kCentre);
    EXPECT_NEAR(glm::length(PointOf(g.motionP[0], i) - expected), 0, 1e-5) << "vertex " << i % g.nu << ", " << i / g.nu;
  }
}

}  // namespace
}  // namespace shl::reyes
