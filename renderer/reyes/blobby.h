// Blobby (RISpec 3.2, 5.6): an implicit surface, the level set of a field
// that a small program combines from primitive fields. The renderer
// polygonises the field into a triangle mesh (marching tetrahedra on a
// lattice over the field's bound, each vertex moved onto the level set and
// given the field's gradient as its normal) and renders that as
// PointsPolygons.
//
// Primitive fields ("leaves"), each a function of the squared distance r2
// in its own space, (1 - r2)^3 for r2 < 1 and 0 beyond (as Aqsis), with the
// surface where the combined field is 0.421875 = (1 - 1/4)^3: a lone
// ellipsoid with the identity matrix is a sphere of radius 1/2.
//   1000 f         constant: floats[f]
//   1001 f         ellipsoid: floats[f..f+15] its matrix (unit sphere -> object space)
//   1002 f         segment: floats[f..f+22] end points (6), radius, matrix (16); r
//                  is the distance from the segment over the radius, in the matrix's space
//   1003 s f       repelling plane: needs a depth map; one warning, field 0
// Operations over the values of earlier instructions (numbered in order
// from 0, leaves and operations alike):
//   0 n a...  add     1 n a...  multiply   2 n a...  maximum   3 n a...  minimum
//   4 a b     divide a / b (0 where b is 0)    5 a b     subtract a - b
//   6 a       negate                          7 a       identity
// The field is the last instruction's value (the sum of the leaves when the
// code has no operation).
#pragma once

#include <string>
#include <vector>

#include "renderer/reyes/primitive.h"
#include "renderer/ri/target.h"

namespace shl::reyes {

class BlobbyField {
 public:
  // The level of the surface: the field is above it inside.
  static constexpr double kThreshold = 0.421875;

  // False (with *error) for code that does not parse: unknown opcodes,
  // indices out of range, operands that are not earlier instructions.
  // Warnings (repelling planes, a leaf count that differs from nLeaf) are
  // appended.
  bool Parse(int nLeaf, ri::Ints code, ri::Floats floats, ri::Strings strings, std::string* error,
             std::vector<std::string>& warnings);

  // The field at object-space point p; leafValues (if not null) receives
  // each leaf's own field there, in leaf order.
  double Eval(const DVec3& p, double* leafValues = nullptr) const;
  int Leaves() const { return leafCount_; }
  // Object-space box outside which no ellipsoid or segment reaches (empty
  // when there is none).
  const Box& Bound() const { return bound_; }

 private:
  enum Kind { kConstant, kEllipsoid, kSegment, kZero, kOp };
  struct Item {
    Kind kind = kZero;
    int op = 0;  // kOp: the opcode 0..7
    std::vector<int> args;
    double value = 0;      // kConstant
    Xform spaceFromObject;  // kEllipsoid, kSegment
    DVec3 a{0}, b{0};       // kSegment: end points
    double invRadius2 = 1;  // kSegment: 1 / radius^2
    int leaf = -1;
  };
  std::vector<Item> items_;
  int leafCount_ = 0;
  bool anyOp_ = false;
  Box bound_;
};

// A triangle mesh for PointsPolygons.
struct BlobbyMesh {
  std::vector<int> nVertices, vertices;
  ri::ParamList params;  // "P", "N" (vertex) and the Blobby's own variables
};

// Polygonises field over its bound on a lattice of about `cells` cells
// along the bound's longest side. The Blobby's primitive variables follow:
// constant and uniform ones (one value for the whole Blobby) as constant,
// vertex and varying ones (one value per leaf) blended at each mesh vertex
// by the leaves' fields there; others are dropped with a warning.
BlobbyMesh PolygoniseBlobby(const BlobbyField& field, int cells, const ri::ParamList& params,
                            std::vector<std::string>& warnings);

}  // namespace shl::reyes
