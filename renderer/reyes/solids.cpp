// SolidBegin/SolidEnd: the renderer's side of CSG (csg.h). A "primitive"
// block puts its leaf into the attributes of the geometry inside it;
// "union", "intersection" and "difference" blocks combine the solids
// opened inside them, in order.
#include "renderer/reyes/csg.h"
#include "renderer/reyes/renderer.h"

namespace shl::reyes {

void Renderer::SolidBegin(std::string_view operation) {
  CsgOp op;
  if (!ParseCsgOp(operation, &op)) {
    Warn("SolidBegin \"" + std::string(operation) + "\": unknown operation, taken as \"union\"");
    op = CsgOp::Union;
  }
  OpenSolid open;
  open.savedLeaf = SharedAttributes()->solid;
  if (!openSolids_.empty() && openSolids_.back().node->op == CsgOp::Primitive) {
    // A solid inside a primitive solid: its surfaces bound the enclosing
    // primitive (RISpec allows only geometry there).
    Warn("SolidBegin \"" + std::string(operation) + "\" inside SolidBegin \"primitive\": its geometry is part of "
         "the enclosing primitive solid");
    open.node = openSolids_.back().node;
    openSolids_.push_back(std::move(open));
    return;
  }
  open.node = std::make_shared<CsgNode>();
  open.node->op = op;
  if (!openSolids_.empty()) {
    open.node->parent = openSolids_.back().node.get();
    openSolids_.back().node->children.push_back(open.node);
  }
  if (op == CsgOp::Primitive) {
    // The attributes hold the leaf and, through it, the whole tree (its
    // root owns its children; the aliasing pointer owns the root).
    std::shared_ptr<CsgNode> root = openSolids_.empty() ? open.node : openSolids_.front().node;
    MutableAttributes().solid = std::shared_ptr<const CsgNode>(root, open.node.get());
  } else if (SharedAttributes()->solid) {
    MutableAttributes().solid = nullptr;  // geometry directly in an operation is no solid's
  }
  openSolids_.push_back(std::move(open));
}

void Renderer::SolidEnd() {
  if (openSolids_.empty()) return;  // the front end reports unmatched ends
  if (SharedAttributes()->solid != openSolids_.back().savedLeaf) MutableAttributes().solid = openSolids_.back().savedLeaf;
  openSolids_.pop_back();
}

}  // namespace shl::reyes
