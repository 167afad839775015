// Shadeop prototypes: the signature strings of both plugin interfaces.
//
//   classic table:  "float shadeop_SH_f (float, float, float, float)"
//                   (the name is the C symbol; the SL name is the table's)
//   iterator API:   "uniform matrix getWorld2Eye(uniform string)",
//                   "float shOcclusion(float[], vector)",
//                   "void f(output varying float x[16], string)"
//
// Types: float point vector normal color matrix string (void for results).
// Qualifiers: uniform / varying (unspecified = varying-capable: accepts both),
// output; arrays "[]" (any length) or "[N]"; parameter names are optional.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "util/error.h"

namespace shl::shadeop {

enum class ValueType { Void, Float, Point, Vector, Normal, Color, Matrix, String };

// "float", "point" ...; ParseValueType returns false for unknown names.
std::string_view ValueTypeName(ValueType t);
bool ParseValueType(std::string_view name, ValueType* t);
// Floats per value: 1, 3 (point vector normal color), 16 (matrix); 1 for
// string (one pointer slot), 0 for void.
int ComponentCount(ValueType t);

enum class Detail { Unspecified, Uniform, Varying };

struct ParamType {
  ValueType type = ValueType::Float;
  Detail detail = Detail::Unspecified;
  bool isArray = false;
  int arrayLength = 0;  // for arrays: 0 = any length ("[]"), else N
  bool isOutput = false;
  std::string name;     // optional parameter name

  std::string ToString() const;  // "uniform float[16]"
};

enum class Interface { Classic, Iterator };

struct Prototype {
  ParamType result;                // result.type may be Void
  std::string name;                // function (classic: C symbol) name
  std::vector<ParamType> params;

  std::string ToString() const;    // canonical SL spelling
};

// Parses a prototype string. Classic prototypes reject arrays (that
// interface cannot pass them); qualifiers are accepted in both (for classic
// functions they change nothing: every writeable argument is copied back).
// Errors are one line naming the prototype and the column.
Expected<Prototype> ParsePrototype(std::string_view text, Interface iface);

}  // namespace shl::shadeop
