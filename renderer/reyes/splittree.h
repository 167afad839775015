// The frame's split tree: each primitive is bounded, split or given its
// dice size once per frame, by the first bucket that reaches it, and its
// pieces are shared with the other buckets they reach (Reyes splits once;
// before this tree every bucket split each primitive again from its root).
// A node knows the buckets that keep it (those whose samples its bound
// reaches, among those that kept its parent), so it counts the visits
// still to come and the last one frees the piece and what hangs below it:
// the frame holds only the pieces of buckets not yet done.
//
// What a node becomes does not depend on which bucket reaches it first, so
// the tree, the grids' names and seeds, and the image are the same for any
// number of threads.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "renderer/reyes/bucketing.h"
#include "renderer/reyes/hider.h"
#include "renderer/reyes/primitive.h"

namespace shl::reyes {

struct SplitNode {
  const Primitive* prim = nullptr;   // the piece: `owned`, or a root of the frame's list
  std::unique_ptr<Primitive> owned;  // null for roots
  const Primitive* root = nullptr;   // the frame root this piece comes from
  // The path from the root: a leading 1, then one bit per split (0 past
  // 63 levels, where names stop being unique: such grids are not shared).
  uint64_t path = 1;
  // The first piece of an aggregate (a mesh's face) that is not one itself:
  // the hider's limit on pieces per bucket counts per such tree.
  bool subRoot = false;
  // Buckets that will visit this node (ascending), until it is expanded.
  std::shared_ptr<const std::vector<int>> visitors;
  Box bound;  // DisplacedBound (over motion and displacement)

  // --- filled by SplitTree::Expand
  enum class Kind : uint8_t { Hidden, EyeSplitDrop, Split, Dice };
  Kind kind = Kind::Hidden;
  double raster[4] = {0, 0, 0, 0};  // blurred raster bound (Dice)
  int nu = 0, nv = 0;               // micropolygons per side (Dice)
  // In the order the hider pushes them on its stack: the nearest last, so
  // that it is sampled first (occlusion culling).
  std::vector<std::shared_ptr<SplitNode>> children;
  // The visitors that do not cull it (ascending).
  std::shared_ptr<const std::vector<int>> kept;
  std::atomic<int> remaining{0};  // visits still to come
  // --- perf22: 0 undecided, 1 being decided, 2 decided (Expand). Not a
  // std::once_flag: glibc's call_once makes a futex call for every node
  // decided, waiters or not (about 2% of listing 2.1).
  std::atomic<int> decided{0};

  bool KeptIn(int bucket) const;
  int Users() const { return kept ? int(kept->size()) : 0; }

  // --- dicerate: buckets that dropped this node before it was decided
  // (the hider's limit on pieces per bucket, SplitTree::Drop): its kept
  // list leaves them out, so that its pieces wait for no visit of theirs.
  std::mutex dropMutex;
  std::vector<int> dropped;
  bool keptFixed = false;  // kept is set (under dropMutex): drops come too late to change it
};

class SplitTree {
 public:
  SplitTree(const Options& o, const Camera& cam, const BucketLayout& layout, RenderStats& stats)
      : o_(o), cam_(cam), layout_(layout), stats_(stats) {}
  // A root node for frame primitive p (whose bound is b) visited by buckets.
  static std::shared_ptr<SplitNode> Root(const Primitive& p, const Box& b, std::vector<int> buckets);
  // Decides node once (the first caller; concurrent ones wait for it).
  void Expand(SplitNode& node) const;
  // One bucket has visited node (and taken its children): the last frees
  // the piece and lets go of the children.
  static void Visited(SplitNode& node);
  // --- dicerate: bucket will not visit node's pieces (it stops the node's
  // tree at the hider's limit on pieces). True when node is not decided
  // yet and its decision will leave the bucket out; false when its kept
  // list is fixed already: then the caller (after Expand) drops what the
  // node keeps for the bucket. Either way the caller then calls Visited.
  static bool Drop(SplitNode& node, int bucket);

 private:
  void Decide(SplitNode& node) const;
  void Keep(SplitNode& node, bool straddles) const;
  // Sets node.kept to kept less the buckets that dropped the node.
  static void SetKept(SplitNode& node, std::vector<int> kept);
  void AddChildren(SplitNode& node, std::vector<std::unique_ptr<Primitive>>& pieces, int eyeSplits,
                   bool fromAggregate) const;

  const Options& o_;
  const Camera& cam_;
  const BucketLayout& layout_;
  RenderStats& stats_;
};

}  // namespace shl::reyes
