#include "renderer/reyes/csg.h"

namespace shl::reyes {

bool ParseCsgOp(std::string_view name, CsgOp* op) {
  if (name == "primitive") *op = CsgOp::Primitive;
  else if (name == "union") *op = CsgOp::Union;
  else if (name == "intersection") *op = CsgOp::Intersection;
  else if (name == "difference") *op = CsgOp::Difference;
  else return false;
  return true;
}

bool CsgInside(const CsgNode& n, const std::vector<const CsgNode*>& inside) {
  switch (n.op) {
    case CsgOp::Primitive: return std::find(inside.begin(), inside.end(), &n) != inside.end();
    case CsgOp::Union:
      return std::any_of(n.children.begin(), n.children.end(), [&](const auto& c) { return CsgInside(*c, inside); });
    case CsgOp::Intersection:
      return !n.children.empty() &&
             std::all_of(n.children.begin(), n.children.end(), [&](const auto& c) { return CsgInside(*c, inside); });
    case CsgOp::Difference:
      return !n.children.empty() && CsgInside(*n.children[0], inside) &&
             std::none_of(n.children.begin() + 1, n.children.end(), [&](const auto& c) { return CsgInside(*c, inside); });
  }
  return false;
}

}  // namespace shl::reyes
