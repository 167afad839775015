// Abstract syntax tree of a shading-language source file.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "util/error.h"

namespace shl::sl {

// Value types of the language. Triples are color, point, vector, normal.
enum class BaseType : uint8_t { Void, Float, String, Color, Point, Vector, Normal, Matrix };
const char* BaseTypeName(BaseType t);
inline bool IsTriple(BaseType t) {
  return t == BaseType::Color || t == BaseType::Point || t == BaseType::Vector ||
         t == BaseType::Normal;
}
inline bool IsPointLike(BaseType t) {
  return t == BaseType::Point || t == BaseType::Vector || t == BaseType::Normal;
}
// Floats per shading point of a value of this type (strings are held apart).
inline int Components(BaseType t) {
  return t == BaseType::Float ? 1 : IsTriple(t) ? 3 : t == BaseType::Matrix ? 16 : 0;
}

enum class Detail : uint8_t { Default, Uniform, Varying };

struct Expr;
struct Stmt;
using ExprP = std::unique_ptr<Expr>;
using StmtP = std::unique_ptr<Stmt>;

struct Expr {
  enum Kind {
    Number,     // num
    String,     // text
    Ident,      // text
    Call,       // text(kids...)
    Index,      // kids[0][kids[1]]
    Unary,      // text in {"-", "!"}: kids[0]
    Binary,     // kids[0] text kids[1]
    Assign,     // kids[0] text kids[1], text in {"=", "+=", "-=", "*=", "/="}
    Ternary,    // kids[0] ? kids[1] : kids[2]
    Cast,       // castType ["space"] kids[0]
    Tuple,      // (kids...), a triple or matrix literal
    ArrayInit,  // {kids...}
  };
  Kind kind;
  SourceLocation loc;
  double num = 0;
  std::string text;
  std::string space;  // Cast: optional space or colour-space name
  BaseType castType = BaseType::Void;
  std::vector<ExprP> kids;
};

// A declared type: `output uniform float x[N]`.
struct DeclType {
  BaseType base = BaseType::Float;
  Detail detail = Detail::Default;
  bool output = false;
  bool isExtern = false;
};

struct Declarator {
  std::string name;
  SourceLocation loc;
  bool isArray = false;
  ExprP arraySize;  // null for `x[]` (size from initialiser or argument)
  ExprP init;
};

struct FunctionDef;

struct Stmt {
  enum Kind {
    ExprStmt,     // expr
    Decl,         // type, decls
    If,           // expr ? body[0] : body[1] (body[1] may be null)
    While,        // expr, body[0]
    For,          // init(expr, may be null), expr cond (may be null), step, body[0]
    Break,        // count
    Continue,     // count
    Return,       // expr (may be null)
    Block,        // body...
    Illuminance,  // args, body[0]
    Illuminate,   // args, body[0]
    Solar,        // args, body[0]
    Gather,       // args, body[0] hit, body[1] miss (may be null)
    Function,     // nested function definition
    Empty,
  };
  Kind kind;
  SourceLocation loc;
  ExprP expr, init, step;
  std::vector<ExprP> args;
  std::vector<StmtP> body;
  DeclType type;
  std::vector<Declarator> decls;
  int count = 1;
  std::shared_ptr<FunctionDef> function;
};

struct Param {
  DeclType type;
  Declarator decl;
};

struct FunctionDef {
  std::string name;
  SourceLocation loc;
  std::string shaderType;  // "surface", "light", ... for shaders; "" for functions
  BaseType returnType = BaseType::Void;
  bool returnsArray = false;
  std::vector<Param> params;
  StmtP body;  // a Block
};

struct SourceFile {
  std::vector<std::string> plugins;
  std::vector<SourceLocation> pluginLocs;
  std::vector<std::shared_ptr<FunctionDef>> functions;  // user functions, in order
  std::vector<std::shared_ptr<FunctionDef>> shaders;
};

}  // namespace shl::sl
