#include "shadeops/host/prototype.h"

#include <cctype>
#include <charconv>

namespace shl::shadeop {
namespace {

struct Names {
  ValueType type;
  std::string_view name;
};
constexpr Names kTypeNames[] = {
    {ValueType::Void, "void"},     {ValueType::Float, "float"},   {ValueType::Point, "point"},
    {ValueType::Vector, "vector"}, {ValueType::Normal, "normal"}, {ValueType::Color, "color"},
    {ValueType::Matrix, "matrix"}, {ValueType::String, "string"},
};

// A tiny tokenizer over the prototype text: identifiers, integers and the
// punctuation ( ) [ ] , -- enough for both interfaces' signature syntax.
class Scanner {
 public:
  explicit Scanner(std::string_view s) : s_(s) {}

  void SkipSpace() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool AtEnd() {
    SkipSpace();
    return pos_ >= s_.size();
  }
  bool Accept(char c) {
    SkipSpace();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  char Peek() {
    SkipSpace();
    return pos_ < s_.size() ? s_[pos_] : '\0';
  }
  std::string_view Identifier() {
    SkipSpace();
    size_t b = pos_;
    if (pos_ < s_.size() && (std::isalpha(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_')) {
      while (pos_ < s_.size() &&
             (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_'))
        ++pos_;
    }
    return s_.substr(b, pos_ - b);
  }
  bool Integer(int* v) {
    SkipSpace();
    auto [p, ec] = std::from_chars(s_.data() + pos_, s_.data() + s_.size(), *v);
    if (ec != std::errc() || *v <= 0) return false;
    pos_ = static_cast<size_t>(p - s_.data());
    return true;
  }
  int Column() const { return static_cast<int>(pos_) + 1; }

 private:
  std::string_view s_;
  size_t pos_ = 0;
};

Error FailAt(std::string_view text, int column, std::string what) {
  return Error{"prototype \"" + std::string(text) + "\": column " + std::to_string(column) + ": " +
               what};
}
Error Fail(std::string_view text, Scanner& sc, std::string what) {
  sc.SkipSpace();
  return FailAt(text, sc.Column(), std::move(what));
}

}  // namespace

std::string_view ValueTypeName(ValueType t) {
  for (const Names& n : kTypeNames)
    if (n.type == t) return n.name;
  return "?";
}

bool ParseValueType(std::string_view name, ValueType* t) {
  for (const Names& n : kTypeNames)
    if (n.name == name) {
      *t = n.type;
      return true;
    }
  return false;
}

int ComponentCount(ValueType t) {
  switch (t) {
    case ValueType::Void: return 0;
    case ValueType::Float: return 1;
    case ValueType::Matrix: return 16;
    case ValueType::String: return 1;
    default: return 3;
  }
}

std::string ParamType::ToString() const {
  std::string s;
  if (isOutput) s += "output ";
  if (detail == Detail::Uniform) s += "uniform ";
  if (detail == Detail::Varying) s += "varying ";
  s += ValueTypeName(type);
  if (isArray) s += arrayLength > 0 ? "[" + std::to_string(arrayLength) + "]" : "[]";
  return s;
}

std::string Prototype::ToString() const {
  std::string s = result.ToString() + " " + name + "(";
  for (size_t i = 0; i < params.size(); ++i) s += (i ? ", " : "") + params[i].ToString();
  return s + ")";
}

Expected<Prototype> ParsePrototype(std::string_view text, Interface iface) {
  Scanner sc(text);
  // Qualifiers, a type name, and an optional [] / [N] suffix (arrays may
  // also follow the parameter name, C style: "float c[16]").
  auto parseType = [&](ParamType* p, bool isResult) -> Status {
    for (;;) {
      Scanner save = sc;
      std::string_view word = sc.Identifier();
      if (word == "uniform") p->detail = Detail::Uniform;
      else if (word == "varying") p->detail = Detail::Varying;
      else if (word == "output" && !isResult) p->isOutput = true;
      else {
        sc = save;
        break;
      }
    }
    sc.SkipSpace();
    const int column = sc.Column();
    std::string_view word = sc.Identifier();
    if (word.empty()) return FailAt(text, column, "expected a type name");
    if (!ParseValueType(word, &p->type))
      return FailAt(text, column, "unknown type '" + std::string(word) + "'");
    if (p->type == ValueType::Void && !isResult)
      return FailAt(text, column, "a parameter cannot be void");
    return Status::Ok();
  };
  auto parseArray = [&](ParamType* p) -> Status {
    if (!sc.Accept('[')) return Status::Ok();
    if (p->isArray) return Fail(text, sc, "arrays of arrays are not supported");
    p->isArray = true;
    if (!sc.Accept(']')) {
      if (!sc.Integer(&p->arrayLength)) return Fail(text, sc, "expected an array length or ']'");
      if (!sc.Accept(']')) return Fail(text, sc, "expected ']'");
    }
    if (iface == Interface::Classic)
      return Fail(text, sc, "arrays are not supported by the classic shadeop interface");
    return Status::Ok();
  };

  Prototype proto;
  if (Status s = parseType(&proto.result, true); !s) return s;
  if (sc.Peek() == '[') return Fail(text, sc, "a function cannot return an array");
  proto.name = std::string(sc.Identifier());
  if (proto.name.empty()) return Fail(text, sc, "expected a function name");
  if (!sc.Accept('(')) return Fail(text, sc, "expected '('");
  if (!sc.Accept(')')) {
    Scanner save = sc;
    if (sc.Identifier() == "void" && sc.Accept(')')) {
      // "(void)": no parameters.
    } else {
      sc = save;
      for (;;) {
        ParamType p;
        if (Status s = parseType(&p, false); !s) return s;
        if (Status s = parseArray(&p); !s) return s;
        if (std::isalpha(static_cast<unsigned char>(sc.Peek())) || sc.Peek() == '_') {
          p.name = std::string(sc.Identifier());
          if (Status s = parseArray(&p); !s) return s;
        }
        proto.params.push_back(std::move(p));
        if (sc.Accept(')')) break;
        if (!sc.Accept(',')) return Fail(text, sc, "expected ',' or ')'");
      }
    }
  }
  if (!sc.AtEnd()) return Fail(text, sc, "unexpected text after ')'");
  return proto;
}

}  // namespace shl::shadeop
