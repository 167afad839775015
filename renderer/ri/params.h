// Typed RenderMan parameter lists: "name" value pairs whose type and storage
// class come from Declare, an inline declaration ("uniform float Kd") or the
// standard predeclared names (P, N, Cs, Os, s, t, st, Pw, Pz, ...).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace shl::ri {

// RISpec storage classes. FaceVertex (RISpec 3.3 / PRMan) sizes like FaceVarying.
enum class StorageClass { Constant, Uniform, Varying, Vertex, FaceVarying, FaceVertex };
enum class ParamType { Float, Integer, String, Point, Vector, Normal, Color, HPoint, Matrix, MPoint, Bool };

std::string_view StorageClassName(StorageClass c);
std::string_view ParamTypeName(ParamType t);

// Numbers stored per element: 3 for point/vector/normal, nColor for color, 4 for
// hpoint, 16 for matrix/mpoint, 1 otherwise.
int Components(ParamType t, int nColor = 3);
inline bool IsStringType(ParamType t) { return t == ParamType::String; }
inline bool IsIntType(ParamType t) { return t == ParamType::Integer || t == ParamType::Bool; }

struct Declaration {
  StorageClass storage = StorageClass::Uniform;
  ParamType type = ParamType::Float;
  int arraySize = 1;  // "float[4]" -> 4
  // Values of one element: Components(type) * arraySize.
  int ValuesPerElement(int nColor = 3) const { return Components(type, nColor) * arraySize; }
  // Canonical text "uniform float[2]" (array size only if != 1).
  std::string ToString() const;
  bool operator==(const Declaration&) const = default;
};

// Parses "[class] type[[n]]" (what Declare takes) or, with allowName,
// "[class] type[[n]] name" (an inline declaration). On success returns the
// declaration and stores the name (if any) in *name; on failure returns
// nullopt and a reason in *why.
std::optional<Declaration> ParseDeclaration(std::string_view text, bool allowName, std::string* name,
                                            std::string* why);

// The numbers each storage class takes for one primitive (RISpec section 4.1 /
// appendix tables). For requests that are not primitives every count is 1.
struct ClassCounts {
  size_t uniform = 1, varying = 1, vertex = 1, faceVarying = 1;
  size_t For(StorageClass c) const;
};

struct Param {
  std::string name;        // "Kd", without an inline declaration
  Declaration decl;
  bool inlineDecl = false; // spelled "uniform float Kd" in the input
  // Not declared anywhere, given to a shader request (Surface, LightSource,
  // Imager, ...): the shader that receives it has the real type. decl is
  // "uniform float" or "uniform string" after what the RIB wrote, and the
  // value count is not checked here; the target types it from the shader.
  bool untyped = false;
  // Exactly one of these holds the values, chosen by decl.type.
  std::vector<float> floats;
  std::vector<int> ints;
  std::vector<std::string> strings;

  size_t Size() const;  // number of stored values
  // "uniform float Kd" if declared inline, else "Kd".
  std::string Spelling() const;
  bool operator==(const Param&) const = default;
};

class ParamList {
 public:
  std::vector<Param> params;

  const Param* Find(std::string_view name) const;
  // Convenience lookups: the first value of a parameter or a fallback.
  float GetFloat(std::string_view name, float fallback) const;
  int GetInt(std::string_view name, int fallback) const;
  std::string GetString(std::string_view name, std::string_view fallback) const;

  Param& Add(std::string name, Declaration decl) {
    Param& p = params.emplace_back();
    p.name = std::move(name);
    p.decl = decl;
    return p;
  }
  bool empty() const { return params.empty(); }
  size_t size() const { return params.size(); }
  auto begin() const { return params.begin(); }
  auto end() const { return params.end(); }
  bool operator==(const ParamList&) const = default;
};

// The name -> declaration table: predeclared standard names plus Declare'd
// ones. Names of Option and Attribute parameters are also looked up as
// "namespace:name" ("searchpath:archive", "visibility:camera").
class Dictionary {
 public:
  Dictionary();  // with the standard predeclarations
  void Declare(std::string name, Declaration d) { table_[std::move(name)] = d; }
  const Declaration* Find(std::string_view name) const;
  const Declaration* Find(std::string_view scope, std::string_view name) const;

 private:
  std::unordered_map<std::string, Declaration> table_;
};

// Checks every parameter's value count against counts (times nColor for
// colors); returns an empty string or a reason naming the first bad parameter.
std::string CheckParamSizes(const ParamList& params, const ClassCounts& counts, int nColor);

}  // namespace shl::ri
