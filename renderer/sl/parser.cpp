#include "renderer/sl/parser.h"

#include <cmath>
#include <cstring>

namespace shl::sl {

const char* BaseTypeName(BaseType t) {
  switch (t) {
    case BaseType::Void: return "void";
    case BaseType::Float: return "float";
    case BaseType::String: return "string";
    case BaseType::Color: return "color";
    case BaseType::Point: return "point";
    case BaseType::Vector: return "vector";
    case BaseType::Normal: return "normal";
    case BaseType::Matrix: return "matrix";
  }
  return "?";
}

namespace {

struct ParseError {
  SourceLocation loc;
  std::string message;
};

constexpr int kMaxDepth = 200;

bool TypeKeyword(const std::string& s, BaseType& t) {
  static const std::pair<const char*, BaseType> kTypes[] = {
      {"float", BaseType::Float},   {"string", BaseType::String}, {"color", BaseType::Color},
      {"point", BaseType::Point},   {"vector", BaseType::Vector}, {"normal", BaseType::Normal},
      {"matrix", BaseType::Matrix}, {"void", BaseType::Void}};
  for (auto& [name, type] : kTypes)
    if (s == name) {
      t = type;
      return true;
    }
  return false;
}

bool ShaderKeyword(const std::string& s) {
  return s == "surface" || s == "light" || s == "displacement" || s == "volume" ||
         s == "imager";
}

class Parser {
 public:
  Parser(const std::vector<Token>& t, Diagnostics& d) : toks_(t), diags_(d) {}

  SourceFile File() {
    SourceFile file;
    while (!AtEnd()) {
      size_t before = pos_;
      try {
        TopLevel(file);
      } catch (const ParseError& e) {
        diags_.Error(e.loc, e.message);
        SkipTopLevel();
      }
      if (pos_ == before) ++pos_;
    }
    return file;
  }

 private:
  const Token& Peek(int k = 0) const {
    size_t i = std::min(pos_ + k, toks_.size() - 1);
    return toks_[i];
  }
  bool AtEnd() const { return Peek().kind == Tok::End; }
  bool Is(const char* p, int k = 0) const {
    const Token& t = Peek(k);
    return (t.kind == Tok::Punct || t.kind == Tok::Ident) && t.text == p;
  }
  const Token& Next() {
    const Token& t = Peek();
    if (pos_ < toks_.size() - 1) ++pos_;
    return t;
  }
  [[noreturn]] void Fail(const SourceLocation& loc, std::string msg) {
    throw ParseError{loc, std::move(msg)};
  }
  std::string Describe(const Token& t) const {
    switch (t.kind) {
      case Tok::End: return "end of file";
      case Tok::String: return "string \"" + t.text + "\"";
      default: return "'" + t.text + "'";
    }
  }
  void Expect(const char* p) {
    if (!Is(p)) Fail(Peek().loc, std::string("expected '") + p + "' but found " + Describe(Peek()));
    Next();
  }
  std::string ExpectIdent(const char* what) {
    if (Peek().kind != Tok::Ident) Fail(Peek().loc, std::string("expected ") + what +
                                                    " but found " + Describe(Peek()));
    return Next().text;
  }

  struct DepthGuard {
    Parser& p;
    DepthGuard(Parser& parser, const SourceLocation& loc) : p(parser) {
      if (++p.depth_ > kMaxDepth) {
        --p.depth_;
        p.Fail(loc, "nesting too deep");
      }
    }
    ~DepthGuard() { --p.depth_; }
  };

  void SkipTopLevel() {
    // Resynchronise after an error: skip to the end of the current definition.
    int level = 0;
    while (!AtEnd()) {
      const Token& t = Next();
      if (t.kind != Tok::Punct) continue;
      if (t.text == "{") ++level;
      if (t.text == "}" && --level <= 0) return;
      if (t.text == ";" && level == 0) return;
    }
  }

  void TopLevel(SourceFile& file) {
    if (Is("plugin")) {
      SourceLocation loc = Next().loc;
      if (Peek().kind != Tok::String) Fail(Peek().loc, "expected a plugin name string");
      file.plugins.push_back(Next().text);
      file.pluginLocs.push_back(loc);
      Expect(";");
      return;
    }
    if (Is(";")) {
      Next();
      return;
    }
    auto fn = std::make_shared<FunctionDef>();
    fn->loc = Peek().loc;
    if (ShaderKeyword(Peek().text) && Peek().kind == Tok::Ident && Peek(1).kind == Tok::Ident) {
      fn->shaderType = Next().text;
      fn->name = ExpectIdent("a shader name");
      Formals(*fn, true);
      fn->body = Block();
      file.shaders.push_back(fn);
      return;
    }
    file.functions.push_back(FunctionDefinition());
  }

  std::shared_ptr<FunctionDef> FunctionDefinition() {
    auto fn = std::make_shared<FunctionDef>();
    fn->loc = Peek().loc;
    BaseType t;
    if (Peek().kind == Tok::Ident && TypeKeyword(Peek().text, t)) {
      Next();
      fn->returnType = t;
      if (Is("[") && Is("]", 1)) {  // functions returning arrays: float[] f(...)
        Next(), Next();
        fn->returnsArray = true;
      }
    }
    fn->loc = Peek().loc;
    fn->name = ExpectIdent("a function name");
    Formals(*fn, false);
    fn->body = Block();
    return fn;
  }

  // Qualifiers and a type: [extern] [output] [uniform|varying] type
  bool DeclTypeAhead() const {
    int k = 0;
    while (Is("extern", k) || Is("output", k) || Is("uniform", k) || Is("varying", k)) ++k;
    BaseType t;
    return Peek(k).kind == Tok::Ident && TypeKeyword(Peek(k).text, t) &&
           Peek(k).text != "void" && (k > 0 || Peek(k + 1).kind == Tok::Ident);
  }
  DeclType ParseDeclType() {
    DeclType d;
    for (;;) {
      if (Is("extern")) d.isExtern = true;
      else if (Is("output")) d.output = true;
      else if (Is("uniform")) d.detail = Detail::Uniform;
      else if (Is("varying")) d.detail = Detail::Varying;
      else break;
      Next();
    }
    BaseType t;
    if (Peek().kind != Tok::Ident || !TypeKeyword(Peek().text, t) || t == BaseType::Void)
      Fail(Peek().loc, "expected a type but found " + Describe(Peek()));
    Next();
    d.base = t;
    return d;
  }
  Declarator ParseDeclarator(bool allowInit) {
    Declarator d;
    d.loc = Peek().loc;
    d.name = ExpectIdent("a variable name");
    if (Is("[")) {
      Next();
      d.isArray = true;
      if (!Is("]")) d.arraySize = Expression();
      Expect("]");
    }
    if (allowInit && Is("=")) {
      Next();
      d.init = Is("{") ? ArrayInitialiser() : Expression();
    }
    return d;
  }

  void Formals(FunctionDef& fn, bool shader) {
    Expect("(");
    while (!Is(")")) {
      if (AtEnd()) Fail(Peek().loc, "unterminated parameter list");
      DeclType type = ParseDeclType();
      for (;;) {
        Param p;
        p.type = type;
        p.decl = ParseDeclarator(true);
        fn.params.push_back(std::move(p));
        if (Is(",") && !DeclTypeAhead()) {
          Next();
          continue;
        }
        break;
      }
      if (Is(";") || Is(",")) {
        Next();
        continue;
      }
      if (!Is(")")) Fail(Peek().loc, "expected ';' or ')' after a parameter but found " +
                                         Describe(Peek()));
    }
    Next();
  }

  StmtP Block() {
    auto s = std::make_unique<Stmt>();
    s->kind = Stmt::Block;
    s->loc = Peek().loc;
    DepthGuard g(*this, s->loc);
    Expect("{");
    while (!Is("}")) {
      if (AtEnd()) Fail(s->loc, "unterminated block (missing '}')");
      size_t before = pos_;
      try {
        s->body.push_back(Statement());
      } catch (const ParseError& e) {
        if (e.message == "nesting too deep") throw;
        diags_.Error(e.loc, e.message);
        SkipStatement();
      }
      if (pos_ == before) Next();
    }
    Next();
    return s;
  }

  void SkipStatement() {
    int level = 0;
    while (!AtEnd()) {
      if (Is("}") && level == 0) return;
      const Token& t = Next();
      if (t.kind != Tok::Punct) continue;
      if (t.text == "{") ++level;
      if (t.text == "}" && --level == 0) return;
      if (t.text == ";" && level == 0) return;
    }
  }

  StmtP Make(Stmt::Kind k, const SourceLocation& loc) {
    auto s = std::make_unique<Stmt>();
    s->kind = k;
    s->loc = loc;
    return s;
  }

  std::vector<ExprP> ParenArgs() {
    std::vector<ExprP> args;
    Expect("(");
    if (!Is(")")) {
      for (;;) {
        args.push_back(Expression());
        if (!Is(",")) break;
        Next();
      }
    }
    Expect(")");
    return args;
  }

  StmtP Statement() {
    const Token& t = Peek();
    SourceLocation loc = t.loc;
    DepthGuard g(*this, loc);
    if (Is("{")) return Block();
    if (Is(";")) {
      Next();
      return Make(Stmt::Empty, loc);
    }
    if (t.kind == Tok::Ident) {
      const std::string& w = t.text;
      if (w == "if") {
        Next();
        auto s = Make(Stmt::If, loc);
        Expect("(");
        s->expr = Expression();
        Expect(")");
        s->body.push_back(Statement());
        if (Is("else")) {
          Next();
          s->body.push_back(Statement());
        }
        return s;
      }
      if (w == "while") {
        Next();
        auto s = Make(Stmt::While, loc);
        Expect("(");
        s->expr = Expression();
        Expect(")");
        s->body.push_back(Statement());
        return s;
      }
      if (w == "for") {
        Next();
        auto s = Make(Stmt::For, loc);
        Expect("(");
        if (!Is(";")) s->init = Expression();
        Expect(";");
        if (!Is(";")) s->expr = Expression();
        Expect(";");
        if (!Is(")")) s->step = Expression();
        Expect(")");
        s->body.push_back(Statement());
        return s;
      }
      if (w == "break" || w == "continue") {
        Next();
        auto s = Make(w == "break" ? Stmt::Break : Stmt::Continue, loc);
        if (Peek().kind == Tok::Number) {
          double c = Next().number;  // compared as a double: a huge count has no int value
          if (!(c >= 1 && c <= 1000) || c != std::floor(c)) Fail(loc, w + " count must be a whole number from 1 to 1000");
          s->count = int(c);
        }
        Expect(";");
        return s;
      }
      if (w == "return") {
        Next();
        auto s = Make(Stmt::Return, loc);
        if (!Is(";")) s->expr = Expression();
        Expect(";");
        return s;
      }
      if (w == "illuminance" || w == "illuminate" || w == "solar") {
        Next();
        auto s = Make(w == "illuminance" ? Stmt::Illuminance
                      : w == "illuminate" ? Stmt::Illuminate : Stmt::Solar, loc);
        s->args = ParenArgs();
        s->body.push_back(Statement());
        return s;
      }
      if (w == "gather") {
        Next();
        auto s = Make(Stmt::Gather, loc);
        s->args = ParenArgs();
        s->body.push_back(Statement());
        if (Is("else")) {
          Next();
          s->body.push_back(Statement());
        }
        return s;
      }
      BaseType bt;
      // Nested function definition: [type] name ( ... ) {
      if ((TypeKeyword(w, bt) && Peek(1).kind == Tok::Ident && Is("(", 2)) ||
          (w == "void" && Peek(1).kind == Tok::Ident)) {
        auto s = Make(Stmt::Function, loc);
        s->function = FunctionDefinition();
        return s;
      }
      if (DeclTypeAhead()) {
        auto s = Make(Stmt::Decl, loc);
        s->type = ParseDeclType();
        for (;;) {
          s->decls.push_back(ParseDeclarator(true));
          if (!Is(",")) break;
          Next();
        }
        Expect(";");
        return s;
      }
    }
    auto s = Make(Stmt::ExprStmt, loc);
    s->expr = Expression();
    Expect(";");
    return s;
  }

  ExprP MakeE(Expr::Kind k, const SourceLocation& loc) {
    auto e = std::make_unique<Expr>();
    e->kind = k;
    e->loc = loc;
    return e;
  }

  ExprP ArrayInitialiser() {
    auto e = MakeE(Expr::ArrayInit, Peek().loc);
    Expect("{");
    if (!Is("}")) {
      for (;;) {
        e->kids.push_back(Expression());
        if (!Is(",")) break;
        Next();
      }
    }
    Expect("}");
    return e;
  }

  ExprP Expression() {
    DepthGuard g(*this, Peek().loc);
    ExprP lhs = Ternary();
    if (Is("=") || Is("+=") || Is("-=") || Is("*=") || Is("/=")) {
      const Token& op = Next();
      if (lhs->kind != Expr::Ident && lhs->kind != Expr::Index)
        Fail(op.loc, "left side of '" + op.text + "' is not assignable");
      auto e = MakeE(Expr::Assign, op.loc);
      e->text = op.text;
      e->kids.push_back(std::move(lhs));
      e->kids.push_back(Is("{") ? ArrayInitialiser() : Expression());
      return e;
    }
    return lhs;
  }

  ExprP Ternary() {
    ExprP c = Binary(0);
    if (!Is("?")) return c;
    auto e = MakeE(Expr::Ternary, Next().loc);
    e->kids.push_back(std::move(c));
    e->kids.push_back(Expression());
    Expect(":");
    DepthGuard g(*this, Peek().loc);
    e->kids.push_back(Ternary());
    return e;
  }

  // Binary operators from loosest to tightest.
  static int Level(const Token& t) {
    if (t.kind != Tok::Punct) return -1;
    static const char* const kLevels[][4] = {{"||"},           {"&&"},          {"==", "!="},
                                             {"<", ">", "<=", ">="}, {"+", "-"}, {"^"},
                                             {"*", "/"},       {"."}};
    for (int l = 0; l < 8; ++l)
      for (const char* op : kLevels[l])
        if (op && t.text == op) return l;
    return -1;
  }
  ExprP Binary(int level) {
    if (level == 8) return Unary();
    ExprP lhs = Binary(level + 1);
    while (Level(Peek()) == level) {
      const Token& op = Next();
      auto e = MakeE(Expr::Binary, op.loc);
      e->text = op.text;
      e->kids.push_back(std::move(lhs));
      e->kids.push_back(Binary(level + 1));
      lhs = std::move(e);
    }
    return lhs;
  }

  ExprP Unary() {
    DepthGuard g(*this, Peek().loc);
    if (Is("-") || Is("!") || Is("+")) {
      const Token& op = Next();
      ExprP operand = Unary();
      if (op.text == "+") return operand;
      auto e = MakeE(Expr::Unary, op.loc);
      e->text = op.text;
      e->kids.push_back(std::move(operand));
      return e;
    }
    BaseType bt;
    if (Peek().kind == Tok::Ident && TypeKeyword(Peek().text, bt) && bt != BaseType::Void) {
      // Typecast: type ["space"] expression
      auto e = MakeE(Expr::Cast, Next().loc);
      e->castType = bt;
      if (Peek().kind == Tok::String) e->space = Next().text;
      e->kids.push_back(Unary());
      return e;
    }
    return Postfix();
  }

  ExprP Postfix() {
    ExprP e = Primary();
    while (Is("[")) {
      auto idx = MakeE(Expr::Index, Next().loc);
      idx->kids.push_back(std::move(e));
      idx->kids.push_back(Expression());
      Expect("]");
      e = std::move(idx);
    }
    return e;
  }

  ExprP Primary() {
    const Token& t = Peek();
    switch (t.kind) {
      case Tok::Number: {
        auto e = MakeE(Expr::Number, t.loc);
        e->num = t.number;
        Next();
        return e;
      }
      case Tok::String: {
        auto e = MakeE(Expr::String, t.loc);
        e->text = t.text;
        Next();
        while (Peek().kind == Tok::String) e->text += Next().text;  // "a" "b" concatenates
        return e;
      }
      case Tok::Ident: {
        auto e = MakeE(Expr::Ident, t.loc);
        e->text = t.text;
        Next();
        if (Is("(")) {
          e->kind = Expr::Call;
          e->kids = ParenArgs();
        }
        return e;
      }
      case Tok::Punct:
        if (t.text == "(") {
          SourceLocation loc = Next().loc;
          ExprP first = Expression();
          if (Is(")")) {
            Next();
            return first;
          }
          auto e = MakeE(Expr::Tuple, loc);
          e->kids.push_back(std::move(first));
          while (Is(",")) {
            Next();
            e->kids.push_back(Expression());
          }
          Expect(")");
          if (e->kids.size() != 3 && e->kids.size() != 16)
            Fail(loc, "a parenthesised list needs 3 (triple) or 16 (matrix) values, not " +
                          std::to_string(e->kids.size()));
          return e;
        }
        if (t.text == "{") return ArrayInitialiser();
        break;
      case Tok::End:
        break;
    }
    Fail(t.loc, "expected an expression but found " + Describe(t));
  }

  const std::vector<Token>& toks_;
  Diagnostics& diags_;
  size_t pos_ = 0;
  int depth_ = 0;
};

}  // namespace

SourceFile Parse(const std::vector<Token>& tokens, Diagnostics& diags) {
  if (tokens.empty()) return {};
  Parser p(tokens, diags);
  return p.File();
}

}  // namespace shl::sl
