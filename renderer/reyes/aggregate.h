// A primitive that is a collection of others (a mesh's range of faces,
// polygonmesh.h; what a procedural made, procedural.h): it never dices, it
// splits only to partition itself, and the split tree counts its splits
// neither as eye splits nor against its per-bucket limit on pieces.
#pragma once

#include <memory>
#include <vector>

#include "renderer/reyes/primitive.h"

namespace shl::reyes {

class AggregatePrimitive : public Primitive {
 public:
  bool Aggregate() const override { return true; }
  // Both the camera-space diagonal of the bound: an aggregate splits where
  // it partitions itself, whichever way it is asked to.
  void Extents(const Camera&, bool, double* lenU, double* lenV) const override {
    const Box b = CameraBound();
    *lenU = *lenV = b.Empty() ? 0 : glm::length(b.hi - b.lo);
  }
  void SplitAtDepth(const Camera&, double, std::vector<std::unique_ptr<Primitive>>& out) const override {
    Split(true, out);
  }
  // It splits down to its members, which dice.
  bool HasDiceRate() const override { return false; }
  bool SetDiceRate(const Camera&, double, int) override { return false; }
  bool DiceSize(int, int*, int*, bool* splitU) const override { return *splitU = true, false; }
  void Dice(int, int, const Camera&, Grid&) const override {}
};

}  // namespace shl::reyes
