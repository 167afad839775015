#include "renderer/reyes/splittree.h"

#include <algorithm>

#include "renderer/reyes/displacement.h"

namespace shl::reyes {

bool SplitNode::KeptIn(int bucket) const { return kept && std::binary_search(kept->begin(), kept->end(), bucket); }

std::shared_ptr<SplitNode> SplitTree::Root(const Primitive& p, const Box& b, std::vector<int> buckets) {
  auto node = std::make_shared<SplitNode>();
  node->prim = node->root = &p;
  node->bound = b;
  node->remaining = int(buckets.size());
  node->visitors = std::make_shared<const std::vector<int>>(std::move(buckets));
  return node;
}

void SplitTree::Expand(SplitNode& node) const {
  int state = node.decided.load(std::memory_order_acquire);
  if (state == 2) return;
  if (state == 0 && node.decided.compare_exchange_strong(state, 1, std::memory_order_acquire)) {
    try {
      Decide(node);
    } catch (...) {
      // Undecided again (as call_once leaves it), and the waiters told:
      // one of them decides it, instead of all waiting for ever.
      node.decided.store(0, std::memory_order_release);
      node.decided.notify_all();
      throw;
    }
    node.visitors.reset();
    node.decided.store(2, std::memory_order_release);
    node.decided.notify_all();
    return;
  }
  // Another bucket decides it: wait for its decision.
  while ((state = node.decided.load(std::memory_order_acquire)) != 2) {
    if (state == 0) return Expand(node);  // its decider failed: try again
    node.decided.wait(state, std::memory_order_acquire);
  }
}

bool SplitTree::Drop(SplitNode& node, int bucket) {
  std::lock_guard<std::mutex> lock(node.dropMutex);
  if (node.keptFixed) return false;
  node.dropped.push_back(bucket);
  return true;
}

void SplitTree::SetKept(SplitNode& node, std::vector<int> kept) {
  std::lock_guard<std::mutex> lock(node.dropMutex);
  for (int bucket : node.dropped) kept.erase(std::remove(kept.begin(), kept.end(), bucket), kept.end());
  node.kept = std::make_shared<const std::vector<int>>(std::move(kept));
  node.keptFixed = true;
}

void SplitTree::Visited(SplitNode& node) {
  if (node.remaining.fetch_sub(1, std::memory_order_acq_rel) != 1) return;
  // Every bucket that keeps a descendant kept this node and is done with it.
  node.children.clear();
  node.kept.reset();
  node.owned.reset();
  node.prim = nullptr;
}

// The visitors that keep the node: those whose view pyramid it reaches
// (straddling the eye plane, it has no raster bound; with depth of field
// every one, as the circle of confusion of points near the eye has no
// bound either), else those whose samples its raster bound overlaps.
void SplitTree::Keep(SplitNode& node, bool straddles) const {
  std::vector<int> kept;
  const bool blurred = DofScale(o_, cam_) > 0;
  for (int bucket : *node.visitors) {
    const Rect& r = layout_.samples[size_t(bucket)];
    const bool keep = straddles ? blurred || !OutsidePyramid(cam_, r, node.bound)
                                : r.Overlaps(node.raster[0], node.raster[1], node.raster[2], node.raster[3]);
    if (keep) kept.push_back(bucket);
  }
  stats_.culled += int64_t(node.visitors->size() - kept.size());
  SetKept(node, std::move(kept));
}

void SplitTree::AddChildren(SplitNode& node, std::vector<std::unique_ptr<Primitive>>& pieces, int eyeSplits,
                            bool fromAggregate) const {
  node.kind = SplitNode::Kind::Split;
  ++stats_.splits;
  std::vector<std::shared_ptr<SplitNode>> made;
  for (size_t c = 0; c < pieces.size(); ++c) {
    auto child = std::make_shared<SplitNode>();
    pieces[c]->eyeSplits = eyeSplits;
    child->subRoot = fromAggregate && !pieces[c]->Aggregate();
    child->path = node.path >> 62 ? 0 : (node.path << 1) | c;
    child->root = node.root;
    child->bound = DisplacedBound(*pieces[c]);
    child->visitors = node.kept;
    child->remaining = node.Users();
    child->owned = std::move(pieces[c]);
    child->prim = child->owned.get();
    made.push_back(std::move(child));
  }
  // The nearest last (the top of the hider's stack); paths keep the index.
  std::stable_sort(made.begin(), made.end(),
                   [](const auto& a, const auto& b) { return -a->bound.lo.z < -b->bound.lo.z; });
  node.children = std::move(made);
}

void SplitTree::Decide(SplitNode& node) const {
  const Primitive& p = *node.prim;
  const Box& b = node.bound;
  SetKept(node, {});
  if (b.hi.z < cam_.hither || b.lo.z > cam_.yon) return;
  std::vector<std::unique_ptr<Primitive>> pieces;
  if (cam_.perspective && b.lo.z <= kEyePlane) {
    // Crosses the eye plane: split until the pieces are in front or behind.
    Keep(node, true);
    if (node.kept->empty()) return;
    if (p.Aggregate()) {
      p.Split(true, pieces);
      return AddChildren(node, pieces, p.eyeSplits, true);
    }
    if (p.eyeSplits >= o_.eyeSplits) {
      ++stats_.eyeSplitDrops;
      node.kind = SplitNode::Kind::EyeSplitDrop;
      return;
    }
    // Cut at the depth, then in half, in turn: the depth cut keeps whole
    // what is in front (a floor around the eye), halving shrinks what
    // still straddles (a curved piece's bulge, a sliver at the cut).
    if (p.eyeSplits % 2 == 0) {
      p.SplitAtDepth(cam_, EyeSplitDepth(cam_), pieces);
    } else {
      double lu, lv;
      p.Extents(cam_, false, &lu, &lv);
      p.Split(lu >= lv, pieces);
    }
    return AddChildren(node, pieces, p.eyeSplits + 1, false);
  }
  (void)BlurredRasterBound(o_, cam_, b, node.raster);  // in front of the eye plane: it has one
  Keep(node, false);
  if (node.kept->empty()) return;
  // Roots had their chance in RenderFrame; pieces of splits fix theirs here.
  if (!p.HasDiceRate() && !(node.owned && node.owned->SetDiceRate(cam_, MicroSide(p), o_.gridSize))) {
    double lu, lv;
    p.Extents(cam_, true, &lu, &lv);
    p.Split(lu >= lv, pieces);
    return AddChildren(node, pieces, p.eyeSplits, p.Aggregate());
  }
  bool splitU = false;
  if (!p.DiceSize(o_.gridSize, &node.nu, &node.nv, &splitU)) {
    p.Split(splitU, pieces);
    return AddChildren(node, pieces, p.eyeSplits, p.Aggregate());
  }
  node.kind = SplitNode::Kind::Dice;
}

}  // namespace shl::reyes
