#include "renderer/ri/params.h"

#include <charconv>

namespace shl::ri {

namespace {

struct Named {
  std::string_view name;
  int value;
};

constexpr Named kClasses[] = {
    {"constant", int(StorageClass::Constant)},     {"uniform", int(StorageClass::Uniform)},
    {"varying", int(StorageClass::Varying)},       {"vertex", int(StorageClass::Vertex)},
    {"facevarying", int(StorageClass::FaceVarying)}, {"facevertex", int(StorageClass::FaceVertex)},
};
constexpr Named kTypes[] = {
    {"float", int(ParamType::Float)},   {"integer", int(ParamType::Integer)}, {"int", int(ParamType::Integer)},
    {"string", int(ParamType::String)}, {"point", int(ParamType::Point)},     {"vector", int(ParamType::Vector)},
    {"normal", int(ParamType::Normal)}, {"color", int(ParamType::Color)},     {"hpoint", int(ParamType::HPoint)},
    {"matrix", int(ParamType::Matrix)}, {"mpoint", int(ParamType::MPoint)},   {"bool", int(ParamType::Bool)},
};

// Splits off the next whitespace-separated word of s.
std::string_view NextWord(std::string_view& s) {
  size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) {
    s = {};
    return {};
  }
  size_t e = s.find_first_of(" \t\r\n", b);
  if (e == std::string_view::npos) e = s.size();
  std::string_view w = s.substr(b, e - b);
  s.remove_prefix(e);
  return w;
}

template <size_t N>
const Named* Lookup(const Named (&table)[N], std::string_view w) {
  for (const Named& n : table)
    if (n.name == w) return &n;
  return nullptr;
}

}  // namespace

std::string_view StorageClassName(StorageClass c) {
  for (const Named& n : kClasses)
    if (n.value == int(c)) return n.name;
  return "?";
}

std::string_view ParamTypeName(ParamType t) {
  for (const Named& n : kTypes)
    if (n.value == int(t)) return n.name;
  return "?";
}

int Components(ParamType t, int nColor) {
  switch (t) {
    case ParamType::Point:
    case ParamType::Vector:
    case ParamType::Normal: return 3;
    case ParamType::Color: return nColor;
    case ParamType::HPoint: return 4;
    case ParamType::Matrix:
    case ParamType::MPoint: return 16;
    default: return 1;
  }
}

std::string Declaration::ToString() const {
  std::string s(StorageClassName(storage));
  s += ' ';
  s += ParamTypeName(type);
  if (arraySize != 1) s += "[" + std::to_string(arraySize) + "]";
  return s;
}

std::optional<Declaration> ParseDeclaration(std::string_view text, bool allowName, std::string* name,
                                            std::string* why) {
  Declaration d;
  std::string_view rest = text;
  std::string_view w = NextWord(rest);
  if (const Named* c = Lookup(kClasses, w)) {
    d.storage = StorageClass(c->value);
    w = NextWord(rest);
  }
  // The array size may be glued to the type ("float[2]") or separate ("float [2]").
  std::string_view typeWord = w, size;
  if (size_t b = w.find('['); b != std::string_view::npos) {
    typeWord = w.substr(0, b);
    size = w.substr(b);
  } else if (!rest.empty()) {
    std::string_view peek = rest;
    std::string_view next = NextWord(peek);
    if (!next.empty() && next[0] == '[') {
      size = next;
      rest = peek;
    }
  }
  const Named* t = Lookup(kTypes, typeWord);
  if (!t) {
    if (why) *why = "unknown type '" + std::string(typeWord) + "' in declaration \"" + std::string(text) + "\"";
    return std::nullopt;
  }
  d.type = ParamType(t->value);
  if (!size.empty()) {
    if (size.size() < 3 || size.back() != ']') {
      if (why) *why = "bad array size in declaration \"" + std::string(text) + "\"";
      return std::nullopt;
    }
    std::string_view digits = size.substr(1, size.size() - 2);
    int n = 0;
    auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
    if (ec != std::errc() || p != digits.data() + digits.size() || n < 1 || n > 1 << 20) {
      if (why) *why = "bad array size in declaration \"" + std::string(text) + "\"";
      return std::nullopt;
    }
    d.arraySize = n;
  }
  std::string_view nm = NextWord(rest);
  if (!NextWord(rest).empty() || (nm.empty() && allowName) || (!nm.empty() && !allowName)) {
    if (why) *why = "malformed declaration \"" + std::string(text) + "\"";
    return std::nullopt;
  }
  if (name) *name = std::string(nm);
  return d;
}

size_t ClassCounts::For(StorageClass c) const {
  switch (c) {
    case StorageClass::Constant: return 1;
    case StorageClass::Uniform: return uniform;
    case StorageClass::Varying: return varying;
    case StorageClass::Vertex: return vertex;
    case StorageClass::FaceVarying:
    case StorageClass::FaceVertex: return faceVarying;
  }
  return 1;
}

size_t Param::Size() const {
  if (IsStringType(decl.type)) return strings.size();
  if (IsIntType(decl.type)) return ints.size();
  return floats.size();
}

std::string Param::Spelling() const { return inlineDecl ? decl.ToString() + " " + name : name; }

const Param* ParamList::Find(std::string_view name) const {
  for (const Param& p : params)
    if (p.name == name) return &p;
  return nullptr;
}

float ParamList::GetFloat(std::string_view name, float fallback) const {
  const Param* p = Find(name);
  if (p && !p->floats.empty()) return p->floats[0];
  if (p && !p->ints.empty()) return float(p->ints[0]);
  return fallback;
}

int ParamList::GetInt(std::string_view name, int fallback) const {
  const Param* p = Find(name);
  if (p && !p->ints.empty()) return p->ints[0];
  if (p && !p->floats.empty()) return int(p->floats[0]);
  return fallback;
}

std::string ParamList::GetString(std::string_view name, std::string_view fallback) const {
  const Param* p = Find(name);
  if (p && !p->strings.empty()) return p->strings[0];
  return std::string(fallback);
}

Dictionary::Dictionary() {
  // The standard predeclared names of RISpec 3.2 (table 3.x and the standard
  // shaders' parameters) plus common Option/Attribute names as scope:name.
  static constexpr std::pair<std::string_view, std::string_view> kStandard[] = {
      {"P", "vertex point"}, {"Pw", "vertex hpoint"}, {"Pz", "vertex float"}, {"N", "varying normal"},
      {"Np", "uniform normal"}, {"Cs", "varying color"}, {"Os", "varying color"}, {"s", "varying float"},
      {"t", "varying float"}, {"st", "varying float[2]"}, {"width", "varying float"},
      {"constantwidth", "constant float"}, {"Ka", "uniform float"}, {"Kd", "uniform float"},
      {"Ks", "uniform float"}, {"Kr", "uniform float"}, {"roughness", "uniform float"},
      {"texturename", "uniform string"}, {"specularcolor", "uniform color"}, {"intensity", "uniform float"},
      {"lightcolor", "uniform color"}, {"from", "uniform point"}, {"to", "uniform point"},
      {"coneangle", "uniform float"}, {"conedeltaangle", "uniform float"},
      {"beamdistribution", "uniform float"}, {"mindistance", "uniform float"},
      {"maxdistance", "uniform float"}, {"distance", "uniform float"}, {"background", "uniform color"},
      {"amplitude", "uniform float"}, {"fov", "uniform float"}, {"origin", "uniform integer[2]"},
      {"name", "uniform string"}, {"shadowname", "uniform string"}, {"bias", "uniform float"},
      {"samples", "uniform float"}, {"filename", "uniform string"}, {"sphere", "uniform float"},
      {"coordinatesystem", "uniform string"}, {"quantize", "uniform float[4]"}, {"dither", "uniform float"},
      {"exposure", "uniform float[2]"}, {"compression", "uniform string"}, {"jitter", "uniform integer"},
      {"depthfilter", "uniform string"}, {"gridsize", "uniform integer"}, {"bucketsize", "uniform integer[2]"},
      {"texturememory", "uniform integer"}, {"shadingrate", "uniform float"}, {"type", "uniform string"},
      {"format", "uniform string"}, {"maxerror", "uniform float"}, {"interpolation", "uniform string"},
      {"searchpath:archive", "uniform string"}, {"searchpath:shader", "uniform string"},
      {"searchpath:texture", "uniform string"}, {"searchpath:display", "uniform string"},
      {"searchpath:procedural", "uniform string"}, {"searchpath:resource", "uniform string"},
      {"limits:eyesplits", "uniform integer"}, {"limits:gridsize", "uniform integer"},
      {"limits:bucketsize", "uniform integer[2]"}, {"limits:texturememory", "uniform integer"},
      {"visibility:camera", "uniform integer"}, {"visibility:diffuse", "uniform integer"},
      {"visibility:specular", "uniform integer"}, {"visibility:transmission", "uniform integer"},
      {"visibility:photon", "uniform integer"}, {"visibility:trace", "uniform integer"},
      {"cull:hidden", "uniform integer"}, {"cull:backfacing", "uniform integer"},
      {"dice:binary", "uniform integer"}, {"dice:rasterorient", "uniform integer"},
      {"dice:hair", "uniform integer"}, {"trace:maxdepth", "uniform integer"},
      {"trace:bias", "uniform float"}, {"trace:displacements", "uniform integer"},
      {"light:nsamples", "uniform integer"}, {"light:shadows", "uniform string"},
      {"identifier:name", "uniform string"}, {"identifier:id", "uniform integer"},
      {"displacementbound:sphere", "uniform float"},
      {"displacementbound:coordinatesystem", "uniform string"},
      {"shadow:bias", "uniform float"}, {"statistics:endofframe", "uniform integer"},
      {"statistics:filename", "uniform string"}, {"render:minsamples", "uniform integer"},
  };
  for (const auto& [name, decl] : kStandard) {
    auto d = ParseDeclaration(decl, false, nullptr, nullptr);
    table_.emplace(std::string(name), *d);
  }
}

const Declaration* Dictionary::Find(std::string_view name) const {
  auto it = table_.find(std::string(name));
  return it == table_.end() ? nullptr : &it->second;
}

const Declaration* Dictionary::Find(std::string_view scope, std::string_view name) const {
  if (!scope.empty()) {
    std::string key;
    key.reserve(scope.size() + name.size() + 1);
    key.append(scope).append(":").append(name);
    if (auto it = table_.find(key); it != table_.end()) return &it->second;
  }
  return Find(name);
}

std::string CheckParamSizes(const ParamList& params, const ClassCounts& counts, int nColor) {
  for (const Param& p : params) {
    if (p.untyped) continue;  // the receiving shader sizes it
    size_t want = counts.For(p.decl.storage) * size_t(p.decl.ValuesPerElement(nColor));
    if (p.Size() != want)
      return "parameter \"" + p.name + "\" (" + p.decl.ToString() + ") has " + std::to_string(p.Size()) +
             " values, expected " + std::to_string(want);
  }
  return {};
}

}  // namespace shl::ri
