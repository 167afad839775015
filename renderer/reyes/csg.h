// Constructive solid geometry (SolidBegin/SolidEnd, RISpec 3.2 section
// 5.6): solids are trees whose leaves ("primitive" blocks) are closed
// surfaces and whose inner nodes combine their children by "union",
// "intersection" or "difference" (the first child minus the others).
//
// The hider resolves them per sample, as RISpec describes and PRMan does:
// a solid's surfaces are sampled on both sides and never hide what lies
// behind them; in the sample's depth-sorted fragment list, each crossing
// of a leaf's surface toggles whether the sample's ray is inside that leaf
// (the ray starts outside every solid), and a fragment is kept only where
// the crossing changes whether the ray is inside the whole tree: on the
// boundary of the composite solid. Fragments of other surfaces are kept.
#pragma once

#include <algorithm>
#include <memory>
#include <string_view>
#include <vector>

namespace shl::reyes {

enum class CsgOp { Primitive, Union, Intersection, Difference };

struct CsgNode {
  CsgOp op = CsgOp::Primitive;
  std::vector<std::shared_ptr<CsgNode>> children;
  CsgNode* parent = nullptr;  // null: a tree's root
  const CsgNode* Root() const {
    const CsgNode* n = this;
    while (n->parent) n = n->parent;
    return n;
  }
};

// The operation SolidBegin names; false for an unknown one.
bool ParseCsgOp(std::string_view name, CsgOp* op);

// Whether a ray is inside solid n when it is inside exactly the leaves in
// `inside`.
bool CsgInside(const CsgNode& n, const std::vector<const CsgNode*>& inside);

// One sample's fragments `order`, nearest first; leafOf(f) is the leaf of
// fragment f (null: not part of a solid). Removes the solid fragments that
// are not on their composite solid's boundary. `inside` is scratch space.
template <typename LeafOf>
void KeepCsgBoundary(std::vector<int>& order, LeafOf leafOf, std::vector<const CsgNode*>& inside) {
  inside.clear();
  size_t kept = 0;
  for (int f : order) {
    const CsgNode* leaf = leafOf(f);
    bool keep = true;
    if (leaf) {
      const CsgNode& root = *leaf->Root();
      const bool before = CsgInside(root, inside);
      auto it = std::find(inside.begin(), inside.end(), leaf);
      if (it == inside.end()) inside.push_back(leaf);
      else inside.erase(it);
      keep = CsgInside(root, inside) != before;
    }
    if (keep) order[kept++] = f;
  }
  order.resize(kept);
}

}  // namespace shl::reyes
