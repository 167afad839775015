#include "renderer/sl/compiler.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "renderer/sl/builtins.h"
#include "renderer/sl/parser.h"
#include "renderer/sl/plugintypes.h"
#include "shadeops/host/shadeophost.h"
#include "util/filecheck.h"

namespace shl::sl {

std::string CompileOutput::FirstError() const {
  for (const Diagnostic& d : diagnostics)
    if (d.severity >= Severity::Error) return d.ToString();
  return {};
}

namespace {

// %g keeps huge, infinite and NaN constants printable in messages.
std::string FormatFloat(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", double(v));
  return buf;
}

struct GlobalDef {
  const char* name;
  BaseType type;
  bool varying;
};
const GlobalDef kGlobals[] = {
    {"P", BaseType::Point, true},      {"dPdu", BaseType::Vector, true},
    {"dPdv", BaseType::Vector, true},  {"N", BaseType::Normal, true},
    {"Ng", BaseType::Normal, true},    {"u", BaseType::Float, true},
    {"v", BaseType::Float, true},      {"du", BaseType::Float, true},
    {"dv", BaseType::Float, true},     {"s", BaseType::Float, true},
    {"t", BaseType::Float, true},      {"L", BaseType::Vector, true},
    {"Cl", BaseType::Color, true},     {"Ol", BaseType::Color, true},
    {"Cs", BaseType::Color, true},     {"Os", BaseType::Color, true},
    {"E", BaseType::Point, false},     {"I", BaseType::Vector, true},
    {"Ci", BaseType::Color, true},     {"Oi", BaseType::Color, true},
    {"Ps", BaseType::Point, true},     {"Ns", BaseType::Normal, true},
    {"alpha", BaseType::Float, true},
    {"ncomps", BaseType::Float, false}, {"time", BaseType::Float, false},
    {"dtime", BaseType::Float, false}, {"dPdtime", BaseType::Vector, true},
};

struct Value {
  int reg = -1;
  BaseType type = BaseType::Void;
  bool varying = false;
  int arrayLen = -1;
  bool isConst = false;
  bool tuple = false;  // a bare (a,b,c): converts to any triple type silently
  bool ok() const { return reg >= 0 || type == BaseType::Void; }
};

struct Var {
  int reg = -1;
  BaseType type = BaseType::Float;
  int arrayLen = -1;
  Detail declared = Detail::Default;
  int ordinal = -1;  // inference key; -1 if not inferable
  std::string name;
};

struct FnEntry {
  std::shared_ptr<FunctionDef> def;
  std::vector<std::map<std::string, Var>> env;  // scopes visible at the definition
  std::vector<std::map<std::string, std::vector<FnEntry>>> fnEnv;
};

struct LoopCtx {
  int ordinal;
  int baseDepth;
};

struct FnCtx {
  int result = -1;  // result register (-1 for void)
  BaseType type = BaseType::Void;
  int baseDepth = 0;
  bool extraDepth = false;
  int resultVar = -1;  // index into inferable vars
  std::string name;
};

struct Failure {};  // unwinds a statement after an error has been recorded

// The shader's plugins opened at compile time (all of them, or `found` is false).
struct CompilePlugins {
  std::unique_ptr<shadeop::PluginHost> host;
  std::vector<shadeop::Plugin*> loaded;
  bool found = false;
};


class Lowerer {
 public:
  Lowerer(const SourceFile& file, const FunctionDef& shader, Diagnostics& diags,
          std::set<int>& varyingVars, std::set<int>& varyingLoops)
      : file_(file), shader_(shader), diags_(diags), varyingVars_(varyingVars),
        varyingLoops_(varyingLoops) {}

  bool restart = false;
  const CompilePlugins* plugins = nullptr;  // null or !found: result types from the context

  Program Run() {
    prog_.shaderType = shader_.shaderType;
    prog_.name = shader_.name;
    prog_.sourceFile = shader_.loc.file;
    prog_.plugins = file_.plugins;
    scopes_.emplace_back();
    fnScopes_.emplace_back();
    for (const GlobalDef& g : kGlobals) {
      int r = NewReg(g.type, g.varying, -1, RegKind::Global, g.name);
      Var v;
      v.reg = r;
      v.type = g.type;
      v.declared = g.varying ? Detail::Varying : Detail::Uniform;
      v.name = g.name;
      scopes_[0][g.name] = v;
    }
    for (const auto& f : file_.functions) fnScopes_[0][f->name].push_back(FnEntry{f, {}, {}});
    scopes_.emplace_back();
    fnScopes_.emplace_back();
    // Parameters and their defaults (skipped when the host binds a value).
    for (const Param& p : shader_.params) {
      try {
        Var v = Declare(p.type, p.decl, RegKind::Param);
        prog_.params.push_back(v.reg);
        prog_.regs[size_t(v.reg)].output = p.type.output;
        if (p.decl.init) {
          size_t at = Emit(Op::ParamInit, p.decl.loc, v.reg, -1);
          size_t mark = liveTemps_.size();
          Initialise(v, *p.decl.init, p.decl.loc);
          FreeTemps(mark);
          prog_.code[at].b = int32_t(prog_.code.size());
          // A constant default is also the register's initial value, so the
          // parameter reads right before the shader first runs (surface() from
          // a displacement shader, Shader::Parameter).
          if (prog_.code.size() == at + 2 && prog_.code[at + 1].op == Op::Move) {
            const Reg& src = prog_.regs[size_t(prog_.code[at + 1].b)];
            Reg& dst = prog_.regs[size_t(v.reg)];
            if (src.kind == RegKind::Const && Components(src.type) == Components(dst.type) && src.arrayLen == dst.arrayLen)
              dst.init = src.init, dst.sinit = src.sinit;
          }
        }
      } catch (const Failure&) {
      }
    }
    Statement(*shader_.body);
    return std::move(prog_);
  }

 private:
  // ---- diagnostics ----------------------------------------------------------
  void Err(const SourceLocation& loc, std::string msg) { diags_.Error(loc, std::move(msg)); }
  [[noreturn]] void Fail(const SourceLocation& loc, std::string msg) {
    Err(loc, std::move(msg));
    throw Failure{};
  }
  void Warn(const SourceLocation& loc, std::string msg) { diags_.Warning(loc, std::move(msg)); }
  // A constant index into an array of known length must lie inside it; the
  // test is written so that NaN fails too, and the index is printed as a
  // float because a huge or infinite constant has no int value.
  void CheckConstIndex(const Value& idx, int arrayLen, const SourceLocation& loc) {
    if (!idx.isConst || arrayLen <= 0) return;
    const float k = CData(idx)[0];
    if (!(k >= 0 && k < float(arrayLen)))
      Fail(loc, "array index " + FormatFloat(k) + " out of range [0, " + std::to_string(arrayLen) + ")");
  }

  // ---- registers and code ----------------------------------------------------
  int NewReg(BaseType t, bool varying, int arrayLen, RegKind kind, const std::string& name) {
    if (prog_.regs.size() > 200000) Fail(shader_.loc, "shader too large (too many registers)");
    Reg r;
    r.type = t;
    r.varying = t == BaseType::String ? false : varying;
    r.arrayLen = arrayLen;
    r.kind = kind;
    r.name = name;
    prog_.regs.push_back(std::move(r));
    return int(prog_.regs.size() - 1);
  }
  int Temp(BaseType t, bool varying) {
    if (t == BaseType::String) varying = false;
    auto key = std::make_pair(int(t), varying);
    auto& pool = freeTemps_[key];
    int r;
    if (!pool.empty()) {
      r = pool.back();
      pool.pop_back();
    } else {
      r = NewReg(t, varying, -1, RegKind::Temp, "");
    }
    liveTemps_.push_back(r);
    return r;
  }
  void FreeTemps(size_t mark) {
    for (size_t i = mark; i < liveTemps_.size(); ++i) {
      int r = liveTemps_[i];
      const Reg& g = prog_.regs[size_t(r)];
      freeTemps_[std::make_pair(int(g.type), g.varying)].push_back(r);
    }
    liveTemps_.resize(mark);
    lastResult_ = -1;
  }
  size_t Emit(Op op, const SourceLocation& loc, int a = -1, int b = -1, int c = -1, int d = -1) {
    if (prog_.code.size() > 2000000) Fail(loc, "shader too large (too many instructions)");
    Instr in;
    in.op = op;
    in.a = a, in.b = b, in.c = c, in.d = d;
    in.line = loc.line, in.column = loc.column;
    prog_.code.push_back(in);
    lastResult_ = -1;
    return prog_.code.size() - 1;
  }
  // Emits an instruction whose destination is a new temp; returns it.
  Value EmitOp(Op op, const SourceLocation& loc, BaseType type, bool varying, int b, int c = -1,
               int d = -1) {
    int r = Temp(type, varying);
    Emit(op, loc, r, b, c, d);
    lastResult_ = r;
    return Value{r, type, varying};
  }
  bool Varying(int reg) const { return prog_.regs[size_t(reg)].varying; }

  // ---- constants -------------------------------------------------------------
  Value ConstData(BaseType t, std::vector<float> data, int arrayLen = -1) {
    auto key = std::make_tuple(int(t), arrayLen, data);
    auto it = consts_.find(key);
    if (it != consts_.end()) return Value{it->second, t, false, arrayLen, true};
    int r = NewReg(t, false, arrayLen, RegKind::Const, "");
    prog_.regs[size_t(r)].init = data;
    consts_[key] = r;
    return Value{r, t, false, arrayLen, true};
  }
  Value ConstF(float f) { return ConstData(BaseType::Float, {f}); }
  Value ConstS(const std::string& s) {
    auto it = strings_.find(s);
    if (it != strings_.end()) return Value{it->second, BaseType::String, false, -1, true};
    int r = NewReg(BaseType::String, false, -1, RegKind::Const, "");
    prog_.regs[size_t(r)].sinit = {s};
    strings_[s] = r;
    return Value{r, BaseType::String, false, -1, true};
  }
  const std::vector<float>& CData(const Value& v) const { return prog_.regs[size_t(v.reg)].init; }
  const std::string& CString(const Value& v) const { return prog_.regs[size_t(v.reg)].sinit[0]; }

  // ---- scopes ------------------------------------------------------------------
  const Var* Lookup(const std::string& name) const {
    for (size_t i = scopes_.size(); i-- > 0;) {
      auto it = scopes_[i].find(name);
      if (it != scopes_[i].end()) return &it->second;
    }
    return nullptr;
  }
  Value VarValue(const Var& v) const {
    return Value{v.reg, v.type, Varying(v.reg), v.arrayLen, false};
  }

  // Creates a variable or parameter (registering it in the current scope).
  Var Declare(const DeclType& t, const Declarator& d, RegKind kind) {
    Var v;
    v.type = t.base;
    v.declared = t.detail;
    v.name = d.name;
    bool inferable = t.detail == Detail::Default && t.base != BaseType::String;
    if (inferable) v.ordinal = nextOrdinal_++;
    bool varying = t.detail == Detail::Varying || (inferable && varyingVars_.count(v.ordinal));
    if (t.base == BaseType::String && t.detail == Detail::Varying)
      Fail(d.loc, "varying strings are not supported");
    int len = -1;
    Value size;
    if (d.isArray) {
      if (d.arraySize) {
        size = ToFloat(Expression(*d.arraySize), d.arraySize->loc);
        if (size.varying) Fail(d.arraySize->loc, "array size must be uniform");
        if (size.isConst) {
          float f = CData(size)[0];
          if (!(f >= 0) || f > float(1 << 20) || f != std::floor(f))
            Fail(d.arraySize->loc, "bad array size " + FormatFloat(f));
          len = int(f);
        } else {
          len = 0;
        }
      } else if (d.init && d.init->kind == Expr::ArrayInit) {
        len = int(d.init->kids.size());
      } else {
        len = 0;  // parameters of user functions and shader parameters bound at run time
      }
    }
    v.arrayLen = len;
    v.reg = NewReg(t.base, varying, len, kind, d.name);
    if (scopes_.back().count(d.name) && kind != RegKind::Param)
      Warn(d.loc, "'" + d.name + "' redeclared in the same scope");
    scopes_.back()[d.name] = v;
    if (d.isArray && len == 0 && d.arraySize) Emit(Op::ArrayAlloc, d.loc, v.reg, size.reg);
    return v;
  }

  // Marks a variable as needing varying storage, or reports why it cannot.
  void NeedVarying(const Var& v, const SourceLocation& loc, bool becauseContext) {
    if (Varying(v.reg)) return;
    if (v.ordinal >= 0) {
      varyingVars_.insert(v.ordinal);
      prog_.regs[size_t(v.reg)].varying = true;
      restart = true;
      return;
    }
    if (becauseContext)
      Fail(loc, "cannot assign to uniform variable '" + v.name + "' under a varying condition");
    Fail(loc, "cannot assign a varying value to uniform variable '" + v.name + "'");
  }

  // ---- conversions -------------------------------------------------------------
  Value ToFloat(const Value& v, const SourceLocation& loc) {
    if (v.type != BaseType::Float || v.arrayLen >= 0)
      Fail(loc, std::string("expected a float but found ") + Describe(v));
    return v;
  }
  std::string Describe(const Value& v) const {
    std::string s = BaseTypeName(v.type);
    if (v.arrayLen >= 0) s += "[]";
    return s;
  }
  Value Convert(const Value& v, BaseType to, const SourceLocation& loc, bool explicitCast = false) {
    if (v.type == to) return v;
    if (v.arrayLen >= 0) Fail(loc, "cannot convert an array of " + std::string(BaseTypeName(v.type)) + " to " + BaseTypeName(to));
    if (v.type == BaseType::Float && IsTriple(to)) {
      if (v.isConst) {
        float f = CData(v)[0];
        return ConstData(to, {f, f, f});
      }
      Value r = EmitOp(Op::FloatToTriple, loc, to, v.varying, v.reg);
      return r;
    }
    if (v.type == BaseType::Float && to == BaseType::Matrix) {
      if (v.isConst) {
        float f = CData(v)[0];
        std::vector<float> m(16, 0.f);
        for (int k = 0; k < 4; ++k) m[size_t(k * 5)] = f;
        return ConstData(to, m);
      }
      return EmitOp(Op::FloatToMatrix, loc, to, v.varying, v.reg);
    }
    if (IsTriple(v.type) && IsTriple(to)) {
      bool colorMix = (v.type == BaseType::Color) != (to == BaseType::Color);
      if (colorMix && !explicitCast && !v.tuple)
        Warn(loc, std::string("implicit conversion from ") + BaseTypeName(v.type) + " to " + BaseTypeName(to));
      Value r = v;
      r.type = to;  // same storage: a reinterpretation
      return r;
    }
    Fail(loc, std::string("cannot convert ") + Describe(v) + " to " + BaseTypeName(to));
  }

  // ---- folding -----------------------------------------------------------------
  std::optional<Value> Fold(Op op, BaseType type, const Value& x, const Value* y) {
    if (!x.isConst || (y && !y->isConst) || x.type == BaseType::String) return std::nullopt;
    const std::vector<float>& a = CData(x);
    const std::vector<float>* b = y ? &CData(*y) : nullptr;
    auto B = [&](size_t k) { return (*b)[k]; };
    std::vector<float> r;
    auto div = [](float p, float q) { return q != 0 ? p / q : 0.f; };
    switch (op) {
      case Op::AddF: r = {a[0] + B(0)}; break;
      case Op::SubF: r = {a[0] - B(0)}; break;
      case Op::MulF: r = {a[0] * B(0)}; break;
      case Op::DivF: r = {div(a[0], B(0))}; break;
      case Op::NegF: r = {-a[0]}; break;
      case Op::Not: r = {a[0] == 0 ? 1.f : 0.f}; break;
      case Op::LtF: r = {a[0] < B(0) ? 1.f : 0.f}; break;
      case Op::LeF: r = {a[0] <= B(0) ? 1.f : 0.f}; break;
      case Op::GtF: r = {a[0] > B(0) ? 1.f : 0.f}; break;
      case Op::GeF: r = {a[0] >= B(0) ? 1.f : 0.f}; break;
      case Op::EqF: r = {a[0] == B(0) ? 1.f : 0.f}; break;
      case Op::NeF: r = {a[0] != B(0) ? 1.f : 0.f}; break;
      case Op::And: r = {a[0] != 0 && B(0) != 0 ? 1.f : 0.f}; break;
      case Op::Or: r = {a[0] != 0 || B(0) != 0 ? 1.f : 0.f}; break;
      case Op::AddT: r = {a[0] + B(0), a[1] + B(1), a[2] + B(2)}; break;
      case Op::SubT: r = {a[0] - B(0), a[1] - B(1), a[2] - B(2)}; break;
      case Op::MulT: r = {a[0] * B(0), a[1] * B(1), a[2] * B(2)}; break;
      case Op::DivT: r = {div(a[0], B(0)), div(a[1], B(1)), div(a[2], B(2))}; break;
      case Op::NegT: r = {-a[0], -a[1], -a[2]}; break;
      case Op::MulFT: r = {a[0] * B(0), a[0] * B(1), a[0] * B(2)}; break;
      case Op::DivTF: r = {div(a[0], B(0)), div(a[1], B(0)), div(a[2], B(0))}; break;
      case Op::Dot: r = {a[0] * B(0) + a[1] * B(1) + a[2] * B(2)}; break;
      case Op::Cross:
        r = {a[1] * B(2) - a[2] * B(1), a[2] * B(0) - a[0] * B(2), a[0] * B(1) - a[1] * B(0)};
        break;
      case Op::EqT: r = {a == *b ? 1.f : 0.f}; break;
      case Op::NeT: r = {a != *b ? 1.f : 0.f}; break;
      default: return std::nullopt;
    }
    return ConstData(type, r);
  }

  Value Arith(Op op, const SourceLocation& loc, BaseType type, const Value& x, const Value& y) {
    if (auto f = Fold(op, type, x, &y)) return *f;
    return EmitOp(op, loc, type, x.varying || y.varying, x.reg, y.reg);
  }

  BaseType TripleResult(const std::string& op, BaseType a, BaseType b, const SourceLocation& loc) {
    if (a == b) return (op == "-" && a == BaseType::Point) ? BaseType::Vector : a;
    if ((a == BaseType::Color) != (b == BaseType::Color))
      Fail(loc, std::string("cannot combine ") + BaseTypeName(a) + " and " + BaseTypeName(b) + " with '" + op + "'");
    if (a == BaseType::Point || b == BaseType::Point) return op == "-" && a == b ? BaseType::Vector : BaseType::Point;
    return BaseType::Vector;
  }

  Value Binary(const std::string& op, Value x, Value y, const SourceLocation& loc) {
    if (x.arrayLen >= 0 || y.arrayLen >= 0) Fail(loc, "operator '" + op + "' cannot take arrays");
    BaseType a = x.type, b = y.type;
    if (x.tuple && IsTriple(b)) a = x.type = b;
    if (y.tuple && IsTriple(a)) b = y.type = a;
    auto bad = [&]() -> Value {
      Fail(loc, std::string("operator '") + op + "' cannot combine " + Describe(x) + " and " + Describe(y));
    };
    if (a == BaseType::String || b == BaseType::String) {
      if ((op == "==" || op == "!=") && a == b) {
        if (x.isConst && y.isConst)
          return ConstF((CString(x) == CString(y)) == (op == "==") ? 1.f : 0.f);
        return EmitOp(op == "==" ? Op::EqS : Op::NeS, loc, BaseType::Float, false, x.reg, y.reg);
      }
      return bad();
    }
    bool ff = a == BaseType::Float && b == BaseType::Float;
    if (op == "&&" || op == "||") {
      if (!ff) return bad();
      return Arith(op == "&&" ? Op::And : Op::Or, loc, BaseType::Float, x, y);
    }
    if (op == "<" || op == ">" || op == "<=" || op == ">=") {
      if (!ff) return bad();
      Op o = op == "<" ? Op::LtF : op == ">" ? Op::GtF : op == "<=" ? Op::LeF : Op::GeF;
      return Arith(o, loc, BaseType::Float, x, y);
    }
    if (op == "==" || op == "!=") {
      bool eq = op == "==";
      if (ff) return Arith(eq ? Op::EqF : Op::NeF, loc, BaseType::Float, x, y);
      if (a == BaseType::Matrix || b == BaseType::Matrix) {
        x = Convert(x, BaseType::Matrix, loc), y = Convert(y, BaseType::Matrix, loc);
        return EmitOp(eq ? Op::EqM : Op::NeM, loc, BaseType::Float, x.varying || y.varying, x.reg, y.reg);
      }
      if (a == BaseType::Float) x = Convert(x, b, loc);
      if (b == BaseType::Float) y = Convert(y, a, loc);
      return Arith(eq ? Op::EqT : Op::NeT, loc, BaseType::Float, x, y);
    }
    if (op == ".") {
      if (!IsTriple(a) || !IsTriple(b)) return bad();
      return Arith(Op::Dot, loc, BaseType::Float, x, y);
    }
    if (op == "^") {
      if (!IsTriple(a) || !IsTriple(b)) return bad();
      return Arith(Op::Cross, loc, IsPointLike(a) ? BaseType::Vector : a, x, y);
    }
    // + - * /
    if (ff) {
      Op o = op == "+" ? Op::AddF : op == "-" ? Op::SubF : op == "*" ? Op::MulF : Op::DivF;
      return Arith(o, loc, BaseType::Float, x, y);
    }
    if (a == BaseType::Matrix || b == BaseType::Matrix) {
      if (op == "*" && a == BaseType::Float) return Arith(Op::MulFM, loc, BaseType::Matrix, x, y);
      if (op == "*" && b == BaseType::Float) return Arith(Op::MulFM, loc, BaseType::Matrix, y, x);
      if (a == BaseType::Float) x = Convert(x, BaseType::Matrix, loc), a = BaseType::Matrix;
      if (b == BaseType::Float) y = Convert(y, BaseType::Matrix, loc), b = BaseType::Matrix;
      if (a != BaseType::Matrix || b != BaseType::Matrix) return bad();
      Op o = op == "+" ? Op::AddM : op == "-" ? Op::SubM : op == "*" ? Op::MulM : Op::DivM;
      return Arith(o, loc, BaseType::Matrix, x, y);
    }
    if (op == "*" && a == BaseType::Float) return Arith(Op::MulFT, loc, b, x, y);
    if (op == "*" && b == BaseType::Float) return Arith(Op::MulFT, loc, a, y, x);
    if (op == "/" && b == BaseType::Float) return Arith(Op::DivTF, loc, a, x, y);
    if (a == BaseType::Float) x = Convert(x, b, loc), a = b;
    if (b == BaseType::Float) y = Convert(y, a, loc), b = a;
    if (!IsTriple(a) || !IsTriple(b)) return bad();
    BaseType rt = (op == "+" || op == "-") ? TripleResult(op, a, b, loc)
                  : ((a == BaseType::Color) != (b == BaseType::Color))
                      ? (Fail(loc, std::string("cannot combine ") + BaseTypeName(a) + " and " + BaseTypeName(b) + " with '" + op + "'"), a)
                      : a;
    Op o = op == "+" ? Op::AddT : op == "-" ? Op::SubT : op == "*" ? Op::MulT : Op::DivT;
    return Arith(o, loc, rt, x, y);
  }

  // ---- expressions -------------------------------------------------------------
  Value Expression(const Expr& e, BaseType hint = BaseType::Void) {
    if (++exprDepth_ > 400) {
      --exprDepth_;
      Fail(e.loc, "expression nested too deeply");
    }
    struct Guard {
      int& d;
      ~Guard() { --d; }
    } guard{exprDepth_};
    switch (e.kind) {
      case Expr::Number: return ConstF(float(e.num));
      case Expr::String: return ConstS(e.text);
      case Expr::Ident: {
        if (const Var* v = Lookup(e.text)) return VarValue(*v);
        if (e.text == "PI") return ConstF(float(kPi));
        Fail(e.loc, "unknown variable '" + e.text + "'");
      }
      case Expr::Tuple: return Tuple(e, hint);
      case Expr::ArrayInit: Fail(e.loc, "an array initialiser {...} is only allowed when assigning to an array");
      case Expr::Unary: {
        Value x = Expression(*e.kids[0], hint);
        if (x.arrayLen >= 0) Fail(e.loc, "operator '" + e.text + "' cannot take an array");
        if (e.text == "!") {
          x = ToFloat(x, e.loc);
          if (auto f = Fold(Op::Not, BaseType::Float, x, nullptr)) return *f;
          return EmitOp(Op::Not, e.loc, BaseType::Float, x.varying, x.reg);
        }
        Op op = x.type == BaseType::Float ? Op::NegF : IsTriple(x.type) ? Op::NegT
                : x.type == BaseType::Matrix ? Op::NegM : Op::Nop;
        if (op == Op::Nop) Fail(e.loc, "cannot negate a " + Describe(x));
        if (auto f = Fold(op, x.type, x, nullptr)) return *f;
        Value r = EmitOp(op, e.loc, x.type, x.varying, x.reg);
        return r;
      }
      case Expr::Binary: {
        if (e.text == "&&" || e.text == "||") return Logical(e);
        BaseType h = (e.text == "+" || e.text == "-" || e.text == "*" || e.text == "/") ? hint : BaseType::Void;
        Value x = Expression(*e.kids[0], h);
        Value y = Expression(*e.kids[1], h);
        return Binary(e.text, x, y, e.loc);
      }
      case Expr::Assign: return Assign(e);
      case Expr::Ternary: return Ternary(e, hint);
      case Expr::Cast: return Cast(e);
      case Expr::Index: {
        Value base = Expression(*e.kids[0]);
        Value idx = ToFloat(Expression(*e.kids[1]), e.kids[1]->loc);
        if (base.arrayLen >= 0) {
          CheckConstIndex(idx, base.arrayLen, e.kids[1]->loc);
          return EmitOp(Op::ArrayGet, e.loc, base.type, base.varying || idx.varying, base.reg, idx.reg);
        }
        if (base.type == BaseType::String) {
          // Channel selection of a texture name, "file.tx"[1] (texturing.h).
          if (idx.varying) Fail(e.kids[1]->loc, "texture channel must be uniform");
          return CallBuiltin("texturechannel(sf)s", {base, idx}, e.loc);
        }
        if (IsTriple(base.type)) {
          if (idx.isConst && !(CData(idx)[0] >= 0 && CData(idx)[0] < 3))
            Fail(e.kids[1]->loc, "component index must be 0, 1 or 2");
          if (base.isConst && idx.isConst) return ConstF(CData(base)[size_t(CData(idx)[0])]);
          return EmitOp(Op::CompGet, e.loc, BaseType::Float, base.varying || idx.varying, base.reg, idx.reg);
        }
        Fail(e.loc, "cannot index a " + Describe(base) + (base.type == BaseType::Matrix ? " (use comp(m, row, col))" : ""));
      }
      case Expr::Call: return Call(e, hint);
    }
    Fail(e.loc, "unsupported expression");
  }

  // ---- short-circuit operators ---------------------------------------------------
  // `a && b`, `a || b` and `c ? x : y` evaluate their right side / branches only
  // on the points that need them: the code runs inside an IfBegin/Else/IfEnd
  // mask like an if statement, so side effects, errors and plugin calls never
  // happen on excluded points. When the right side compiles to no
  // instructions (a variable or constant) the single-instruction forms
  // (And/Or/Select) are used instead, as nothing can be skipped.

  // Compiles e as the body of a branch (under a varying mask when `varying`).
  Value BranchValue(const Expr& e, BaseType hint, bool varying) {
    if (varying) ++varyingDepth_;
    struct Restore {
      int& d;
      bool on;
      ~Restore() { if (on) --d; }
    } restore{varyingDepth_, varying};
    return Expression(e, hint);
  }

  Value Logical(const Expr& e) {
    bool isAnd = e.text == "&&";
    Value x = Expression(*e.kids[0]);
    if (x.arrayLen >= 0 || x.type != BaseType::Float)
      Fail(e.loc, "operator '" + e.text + "' needs float operands, not " + Describe(x));
    if (x.isConst) {
      bool decided = isAnd ? CData(x)[0] == 0 : CData(x)[0] != 0;
      if (decided) {
        // The right side is never evaluated, but it is still checked.
        size_t code = prog_.code.size(), args = prog_.args.size();
        Expression(*e.kids[1]);
        prog_.code.resize(code), prog_.args.resize(args);
        lastResult_ = -1;
        return ConstF(isAnd ? 0.f : 1.f);
      }
      Value y = ToFloat(Expression(*e.kids[1]), e.kids[1]->loc);
      return Binary("!=", y, ConstF(0), e.loc);
    }
    // r = (x != 0); where r is 1 (&&) or 0 (||) the right side decides.
    int r = NewReg(BaseType::Float, x.varying, -1, RegKind::Temp, "");
    Emit(Op::NeF, e.loc, r, x.reg, ConstF(0).reg);
    int cond = r;
    if (!isAnd) {
      cond = Temp(BaseType::Float, x.varying);
      Emit(Op::Not, e.loc, cond, r);
    }
    size_t begin = Emit(Op::IfBegin, e.loc, -1, cond);
    size_t bodyStart = prog_.code.size();
    Value y = BranchValue(*e.kids[1], BaseType::Void, x.varying);
    if (y.arrayLen >= 0 || y.type != BaseType::Float)
      Fail(e.kids[1]->loc, "operator '" + e.text + "' needs float operands, not " + Describe(y));
    bool varying = x.varying || y.varying;
    prog_.regs[size_t(r)].varying = varying;
    if (prog_.code.size() == bodyStart) {  // nothing to skip: no branch
      prog_.code.resize(isAnd ? begin : begin - 1);
      Value rv{r, BaseType::Float, varying};
      if (y.isConst) {
        bool yTrue = CData(y)[0] != 0;
        return isAnd ? (yTrue ? rv : ConstF(0)) : (yTrue ? ConstF(1) : rv);
      }
      Emit(isAnd ? Op::And : Op::Or, e.loc, r, r, y.reg);
      return rv;
    }
    Emit(Op::NeF, e.loc, r, y.reg, ConstF(0).reg);
    size_t els = Emit(Op::Else, e.loc);
    size_t end = Emit(Op::IfEnd, e.loc);
    prog_.code[begin].a = int32_t(els);
    prog_.code[els].a = int32_t(end);
    return Value{r, BaseType::Float, varying};
  }

  Value Ternary(const Expr& e, BaseType hint) {
    Value c = ToFloat(Expression(*e.kids[0]), e.kids[0]->loc);
    if (c.isConst) {  // only the taken branch is compiled (the other is still checked)
      bool first = CData(c)[0] != 0;
      size_t code = prog_.code.size(), args = prog_.args.size();
      Expression(*e.kids[first ? 2 : 1], hint);
      prog_.code.resize(code), prog_.args.resize(args);
      lastResult_ = -1;
      Value v = Expression(*e.kids[first ? 1 : 2], hint);
      if (v.arrayLen >= 0) Fail(e.loc, "'?:' cannot select arrays");
      return v;
    }
    // The condition is copied: a branch may assign to its variables.
    int cond = c.reg;
    if (prog_.regs[size_t(c.reg)].kind != RegKind::Temp && prog_.regs[size_t(c.reg)].kind != RegKind::Const) {
      cond = Temp(BaseType::Float, c.varying);
      Emit(Op::Move, e.loc, cond, c.reg);
    }
    size_t begin = Emit(Op::IfBegin, e.loc, -1, cond);
    size_t xStart = prog_.code.size();
    Value x = BranchValue(*e.kids[1], hint, c.varying);
    size_t xMove = Emit(Op::Move, e.loc, -1, x.reg);
    size_t els = Emit(Op::Else, e.loc);
    size_t yStart = prog_.code.size();
    Value y = BranchValue(*e.kids[2], hint, c.varying);
    size_t yMove = Emit(Op::Move, e.loc, -1, y.reg);
    size_t end = Emit(Op::IfEnd, e.loc);
    if (x.type == BaseType::Void || y.type == BaseType::Void) Fail(e.loc, "a '?:' branch has no value");
    if (x.arrayLen >= 0 || y.arrayLen >= 0) Fail(e.loc, "'?:' cannot select arrays");
    BaseType t = x.type;
    if (x.type != y.type) {
      if (x.type == BaseType::Float || y.type == BaseType::Float) {
        t = x.type == BaseType::Float ? y.type : x.type;
        if (!IsTriple(t) && t != BaseType::Matrix)
          Fail(e.loc, std::string("'?:' branches have types ") + BaseTypeName(x.type) + " and " + BaseTypeName(y.type));
      } else {
        Convert(y, x.type, e.loc);  // triples: warns on colour/point mixes, fails otherwise
      }
    }
    if (t == BaseType::String && c.varying)
      Fail(e.loc, "'?:' with a varying condition cannot select strings (strings are uniform)");
    bool varying = c.varying || x.varying || y.varying;
    if (xMove == xStart && yMove == yStart) {
      // Both branches are plain values: one Select, nothing to skip.
      prog_.code.resize(begin);
      x = Convert(x, t, e.loc), y = Convert(y, t, e.loc);
      return EmitOp(Op::Select, e.loc, t, varying, cond, x.reg, y.reg);
    }
    // A float branch widens to the other branch's type: its Move becomes the
    // widening instruction (same operands).
    Op widen = t == BaseType::Matrix ? Op::FloatToMatrix : Op::FloatToTriple;
    if (x.type == BaseType::Float && t != BaseType::Float) prog_.code[xMove].op = widen;
    if (y.type == BaseType::Float && t != BaseType::Float) prog_.code[yMove].op = widen;
    int r = NewReg(t, varying, -1, RegKind::Temp, "");
    prog_.code[xMove].a = r;
    prog_.code[yMove].a = r;
    prog_.code[begin].a = int32_t(els);
    prog_.code[els].a = int32_t(end);
    lastResult_ = -1;
    return Value{r, t, varying};
  }

  Value Tuple(const Expr& e, BaseType hint) {
    std::vector<Value> parts;
    bool allConst = true, varying = false;
    for (const auto& k : e.kids) {
      Value v = ToFloat(Expression(*k), k->loc);
      allConst = allConst && v.isConst;
      varying = varying || v.varying;
      parts.push_back(v);
    }
    BaseType t = e.kids.size() == 16 ? BaseType::Matrix : IsTriple(hint) ? hint : BaseType::Point;
    Value r;
    if (allConst) {
      std::vector<float> data;
      for (auto& p : parts) data.push_back(CData(p)[0]);
      r = ConstData(t, data);
    } else if (t == BaseType::Matrix) {
      r = ConstData(t, std::vector<float>(16, 0.f));
      int m = Temp(t, varying);
      Emit(Op::Move, e.loc, m, r.reg);
      const Builtin* set = FindBuiltin("setcomp(&mfff)x");
      int call = CallIndex(set->key);
      for (int k = 0; k < 16; ++k) {
        int start = int(prog_.args.size());
        prog_.args.insert(prog_.args.end(), {-1, m, ConstF(float(k / 4)).reg, ConstF(float(k % 4)).reg, parts[size_t(k)].reg});
        Emit(Op::Call, e.loc, -1, call, start, 5);
      }
      r = Value{m, t, varying};
    } else {
      int m = Temp(t, varying);
      Emit(Op::FloatToTriple, e.loc, m, ConstF(0).reg);
      for (int k = 0; k < 3; ++k) Emit(Op::CompSet, e.loc, m, ConstF(float(k)).reg, parts[size_t(k)].reg);
      r = Value{m, t, varying};
    }
    r.tuple = !IsTriple(hint) && t != BaseType::Matrix;
    return r;
  }

  Value Cast(const Expr& e) {
    BaseType t = e.castType;
    Value x = Expression(*e.kids[0], t);
    if (x.tuple && IsTriple(t)) x.type = t, x.tuple = false;
    if (t == BaseType::Float || t == BaseType::String) {
      if (!e.space.empty()) Fail(e.loc, std::string("a ") + BaseTypeName(t) + " cast takes no space name");
      return Convert(x, t, e.loc, true);
    }
    Value v = Convert(x, t, e.loc, true);
    if (e.space.empty()) return v;
    Value space = ConstS(e.space);
    if (t == BaseType::Color) {
      Vec3 probe;
      if (!ColorToRgb(e.space, Vec3(0), probe)) Fail(e.loc, "unknown colour space '" + e.space + "'");
      return CallBuiltin("ctransform(ssc)c", {space, ConstS("rgb"), v}, e.loc);
    }
    if (t == BaseType::Matrix) {
      Value m = CallBuiltin("spacematrix(s)m", {space}, e.loc);
      return Binary("*", v, m, e.loc);
    }
    const char* fn = t == BaseType::Point ? "transform(ssp)p" : t == BaseType::Vector ? "vtransform(ssv)v" : "ntransform(ssn)n";
    return CallBuiltin(fn, {space, ConstS("current"), v}, e.loc);
  }

  int CallIndex(const std::string& key) {
    for (size_t i = 0; i < prog_.calls.size(); ++i)
      if (prog_.calls[i] == key) return int(i);
    prog_.calls.push_back(key);
    return int(prog_.calls.size() - 1);
  }

  // Calls a built-in by key with already-converted arguments.
  Value CallBuiltin(const std::string& key, const std::vector<Value>& args, const SourceLocation& loc) {
    const Builtin* b = FindBuiltin(key);
    if (!b) Fail(loc, "internal: no built-in " + key);
    return EmitBuiltin(*b, args, {}, loc);
  }

  // Emits (or folds) a built-in call. outputs[k] = lvalue for output param k.
  Value EmitBuiltin(const Builtin& b, std::vector<Value> args, const std::vector<const Expr*>& outLvalues,
                    const SourceLocation& loc) {
    bool varying = (b.flags & kVarying) != 0 && !(uniformTarget_ && b.name == "random");
    bool allConst = true;
    for (const Value& a : args) {
      varying = varying || a.varying;
      allConst = allConst && a.isConst;
    }
    bool hasOut = false;
    for (bool o : b.outputs) hasOut = hasOut || o;
    if ((b.flags & kPure) && allConst && !hasOut && !args.empty() && b.ret != BaseType::Void) {
      if (auto f = FoldCall(b, args)) return *f;
    }
    Value result;
    if (b.ret != BaseType::Void) result = Value{Temp(b.ret, varying), b.ret, varying};
    // Output arguments go through temporaries, then are stored to the lvalues
    // (masked, with uniform/varying checks).
    std::vector<std::pair<size_t, Value>> outs;
    for (size_t k = 0; k < args.size(); ++k) {
      bool isOut = k < b.outputs.size() ? bool(b.outputs[k]) : (outLvalues.size() > k && outLvalues[k]);
      if (!isOut) continue;
      // An array variable (option("Format", fmt)) is written in place.
      if (args[k].arrayLen >= 0 && k < outLvalues.size() && outLvalues[k] && outLvalues[k]->kind == Expr::Ident) continue;
      bool outVarying = (varying || args[k].varying) && args[k].type != BaseType::String;  // strings are uniform
      Value t{Temp(args[k].type, outVarying), args[k].type, outVarying};
      if (k < b.outputs.size()) Emit(Op::Move, loc, t.reg, args[k].reg);  // setcomp reads it too
      outs.emplace_back(k, args[k]);
      args[k] = t;
    }
    int start = int(prog_.args.size());
    prog_.args.push_back(result.reg);
    for (const Value& a : args) prog_.args.push_back(a.reg);
    Emit(Op::Call, loc, -1, CallIndex(b.key), start, int(args.size() + 1));
    if (result.reg >= 0) lastResult_ = result.reg;
    for (auto& [k, orig] : outs) {
      const Expr* lv = k < outLvalues.size() ? outLvalues[k] : nullptr;
      if (!lv) Fail(loc, "output argument " + std::to_string(k + 1) + " of " + b.name + " must be a variable");
      Store(*lv, args[k], loc);
    }
    return result;
  }

  std::optional<Value> FoldCall(const Builtin& b, const std::vector<Value>& args) {
    std::vector<std::vector<float>> data(args.size() + 1);
    std::vector<std::vector<std::string>> strs(args.size() + 1);
    std::vector<ArgRef> refs(args.size() + 1);
    auto fill = [&](size_t k, BaseType t, const Value* v) {
      ArgRef& r = refs[k];
      r.type = t;
      if (t == BaseType::String) {
        strs[k] = v ? prog_.regs[size_t(v->reg)].sinit : std::vector<std::string>{std::string()};
        if (strs[k].empty()) strs[k].push_back({});
        r.s = strs[k].data();
      } else {
        data[k] = v ? CData(*v) : std::vector<float>(size_t(Components(t)), 0.f);
        if (data[k].size() < size_t(Components(t))) data[k].resize(size_t(Components(t)), 0.f);
        r.f = data[k].data();
      }
      if (v) r.len = v->arrayLen, r.elemStride = size_t(Components(t));
    };
    fill(0, b.ret, nullptr);
    for (size_t k = 0; k < args.size(); ++k) fill(k + 1, args[k].type, &args[k]);
    CallContext c;
    c.n = 1;
    b.fn(c, refs.data(), int(refs.size()));
    if (!c.error.empty()) return std::nullopt;
    if (b.ret == BaseType::String) return ConstS(strs[0][0]);
    return ConstData(b.ret, data[0]);
  }

  static bool IsLvalue(const Expr& e) { return e.kind == Expr::Ident || e.kind == Expr::Index; }

  // Cost of passing `a` for a parameter of type p (-1: impossible).
  static int ArgCost(const Value& a, BaseType p, bool wantArray) {
    if ((a.arrayLen >= 0) != wantArray) return -1;
    if (a.type == p) return 0;
    if (wantArray) return IsTriple(a.type) && IsTriple(p) && (a.type == BaseType::Color) == (p == BaseType::Color) ? 1 : -1;
    if (IsTriple(a.type) && IsTriple(p)) {
      if (a.tuple) return 1;
      return (a.type == BaseType::Color) == (p == BaseType::Color) ? 1 : -1;
    }
    if (a.type == BaseType::Float && IsTriple(p)) return 3;
    if (a.type == BaseType::Float && p == BaseType::Matrix) return 4;
    return -1;
  }

  Value Call(const Expr& e, BaseType hint) {
    // User functions (innermost definition first) take precedence over built-ins.
    for (size_t i = fnScopes_.size(); i-- > 0;) {
      auto it = fnScopes_[i].find(e.text);
      if (it == fnScopes_[i].end()) continue;
      for (const FnEntry& f : it->second)
        if (f.def->params.size() == e.kids.size()) return Inline(f, e, i);
      if (!it->second.empty())
        Fail(e.loc, "function '" + e.text + "' takes " + std::to_string(it->second[0].def->params.size()) +
                        " arguments, not " + std::to_string(e.kids.size()));
    }
    std::vector<Value> args;
    std::vector<const Expr*> lvalues;
    for (const auto& k : e.kids) {
      args.push_back(Expression(*k));
      lvalues.push_back(IsLvalue(*k) ? k.get() : nullptr);
    }
    if (e.text == "spline")
      if (auto v = SplineOfValues(e, args, hint)) return *v;
    const Builtin* best = nullptr;
    double bestCost = 1e9;
    bool named = false;
    for (const Builtin& b : Builtins()) {
      if (b.name != e.text || b.name == "spacematrix") continue;
      named = true;
      size_t fixed = b.params.size();
      if (args.size() < fixed || (!(b.flags & kVariadic) && args.size() != fixed)) continue;
      double cost = 0;
      bool ok = true;
      for (size_t k = 0; k < fixed && ok; ++k) {
        int c = ArgCost(args[k], b.params[k], b.arrays[k]);
        if (c < 0 || (b.outputs[k] && (!lvalues[k] || c > 1))) ok = false;
        cost += c;
      }
      if ((b.flags & kVariadic) && e.text != "printf" && e.text != "format" && e.text != "concat") {
        // ("name", value) pairs
        if ((args.size() - fixed) % 2 != 0) ok = false;
        for (size_t k = fixed; k < args.size() && ok; k += 2)
          if (args[k].type != BaseType::String || args[k].arrayLen >= 0) ok = false;
      }
      if (!ok) continue;
      if (hint != BaseType::Void && b.ret != hint) cost += IsTriple(hint) && IsTriple(b.ret) ? 0.25 : 0.5;
      if (cost < bestCost) bestCost = cost, best = &b;
    }
    if (!best) {
      if (!named && !file_.plugins.empty()) {
        if (plugins && plugins->found) return TypedPluginCall(e, args, lvalues, hint);
        return PluginCall(e, args, hint);
      }
      std::string types;
      for (auto& a : args) types += (types.empty() ? "" : ", ") + Describe(a);
      if (!named) Fail(e.loc, "unknown function '" + e.text + "'");
      Fail(e.loc, "no version of '" + e.text + "' takes (" + types + ")");
    }
    std::vector<const Expr*> outLv(args.size(), nullptr);
    for (size_t k = 0; k < best->params.size(); ++k) {
      if (best->outputs[k]) {
        outLv[k] = lvalues[k];
        if (args[k].type != best->params[k]) args[k].type = best->params[k];  // triples share storage
      } else {
        args[k] = best->arrays[k] ? args[k] : Convert(args[k], best->params[k], e.kids[k]->loc);
      }
    }
    if (e.text == "texture3d") {
      // Channel values are outputs; the options are inputs.
      static const std::set<std::string> kInputs = {"filterradius", "filterscale", "lerp", "radius", "coordsystem",
                                                    "maxdist", "interpolate", "blur", "width", "fill"};
      for (size_t k = best->params.size(); k + 1 < args.size(); k += 2)
        if (args[k].isConst && !kInputs.count(CString(args[k]))) {
          if (!lvalues[k + 1]) Fail(e.kids[k + 1]->loc, "texture3d channel '" + CString(args[k]) + "' needs a variable to write to");
          outLv[k + 1] = lvalues[k + 1];
        }
    }
    return EmitBuiltin(*best, args, outLv, e.loc);
  }

  // spline(["basis",] t, v1, v2, ...): the values (floats, or one triple
  // type) are packed into an array for spline(basis, t, values[]). Array
  // forms are left to the ordinary overloads (nullopt).
  std::optional<Value> SplineOfValues(const Expr& e, const std::vector<Value>& args, BaseType hint) {
    const size_t first = !args.empty() && args[0].type == BaseType::String && args[0].arrayLen < 0 ? 1 : 0;
    if (args.size() < first + 3) return std::nullopt;
    BaseType type = BaseType::Float;
    for (size_t k = first; k < args.size(); ++k) {
      if (args[k].arrayLen >= 0) return std::nullopt;
      if (k > first && type == BaseType::Float && args[k].type != BaseType::Float)
        type = args[k].tuple ? (IsTriple(hint) ? hint : BaseType::Color) : args[k].type;
    }
    if (type != BaseType::Float && !IsTriple(type)) return std::nullopt;
    std::vector<Value> values;
    bool allConst = true, varying = false;
    for (size_t k = first + 1; k < args.size(); ++k) {
      values.push_back(Convert(args[k], type, e.kids[k]->loc));
      allConst = allConst && values.back().isConst;
      varying = varying || values.back().varying;
    }
    const int n = int(values.size());
    Value array;
    if (allConst) {
      std::vector<float> data;
      for (const Value& v : values) data.insert(data.end(), CData(v).begin(), CData(v).end());
      array = ConstData(type, data, n);
    } else {
      array = Value{NewReg(type, varying || varyingDepth_ > 0, n, RegKind::Temp, ""), type, varying || varyingDepth_ > 0, n};
      for (int k = 0; k < n; ++k) Emit(Op::ArraySet, e.loc, array.reg, ConstF(float(k)).reg, values[size_t(k)].reg);
    }
    const Value basis = first ? args[0] : ConstS("catmull-rom");
    const Value t = Convert(args[first], BaseType::Float, e.kids[first]->loc);
    const char code = type == BaseType::Float ? 'f' : type == BaseType::Color ? 'c' : type == BaseType::Point ? 'p'
                      : type == BaseType::Vector ? 'v' : 'n';
    return CallBuiltin(std::string("spline(sf[") + code + ")" + code, {basis, t, array}, e.loc);
  }

  // A plugin call typed by the prototype the plugin declares (read at compile
  // time): the overload, the result type and which arguments are outputs.
  Value TypedPluginCall(const Expr& e, std::vector<Value> args, const std::vector<const Expr*>& lvalues, BaseType hint) {
    std::vector<shadeop::ArgType> types;
    bool anyVarying = false;
    for (size_t k = 0; k < args.size(); ++k) {
      const Value& a = args[k];
      shadeop::ArgType t;
      if (a.type == BaseType::Void || !ToValueType(a.type, t.type)) Fail(e.kids[k]->loc, "argument has no value");
      t.isArray = a.arrayLen >= 0;
      t.arrayLength = std::max(a.arrayLen, 0);
      t.varying = a.varying;
      t.writeable = lvalues[k] != nullptr;
      anyVarying = anyVarying || a.varying;
      types.push_back(t);
    }
    shadeop::ValueType want = shadeop::ValueType::Void;
    if (hint != BaseType::Void) ToValueType(hint, want);
    auto r = plugins->host->Resolve(e.text, types, plugins->loaded, {}, want);
    if (!r) Fail(e.loc, r.message());
    const shadeop::Prototype& proto = *r->prototype;
    BaseType rt = FromValueType(proto.result.type);
    bool varying = proto.result.detail == shadeop::Detail::Varying ||
                   (proto.result.detail == shadeop::Detail::Unspecified && (anyVarying || varyingDepth_ > 0));
    if (rt == BaseType::String) varying = false;
    // Outputs that are not plain variables go through a writeable register
    // and are stored back after the call.
    std::vector<std::pair<const Expr*, Value>> stores;
    for (size_t k = 0; k < args.size(); ++k) {
      const shadeop::ParamType& pt = proto.params[k];
      BaseType want = FromValueType(pt.type);
      if (!pt.isOutput) {
        if (!pt.isArray && args[k].type != want) args[k] = Convert(args[k], want, e.kids[k]->loc);
        continue;
      }
      const Expr& lv = *lvalues[k];  // Resolve accepted it, so it is an lvalue
      bool outVarying = pt.detail == shadeop::Detail::Varying ||
                        (pt.detail == shadeop::Detail::Unspecified && (anyVarying || varyingDepth_ > 0));
      if (want == BaseType::String) outVarying = false;
      if (lv.kind == Expr::Ident) {
        const Var* v = Lookup(lv.text);
        if (!v) Fail(lv.loc, "unknown variable '" + lv.text + "'");
        if (outVarying && !Varying(v->reg)) NeedVarying(*v, lv.loc, true);
        args[k] = VarValue(*v);
        continue;
      }
      if (pt.isArray) Fail(lv.loc, "array output of '" + e.text + "' must be an array variable");
      int t = NewReg(args[k].type, outVarying, -1, RegKind::Local, "");  // Local: writeable for the plugin
      Emit(Op::Move, e.loc, t, args[k].reg);  // in/out: the plugin sees the current value
      Value tv{t, args[k].type, outVarying};
      stores.emplace_back(&lv, tv);
      args[k] = tv;
    }
    std::string key = "plugin:" + e.text + "(";
    for (size_t k = 0; k < args.size(); ++k) key += (k ? "," : "") + Describe(args[k]);
    key += std::string(")") + BaseTypeName(rt);
    Value result;
    if (rt != BaseType::Void) result = Value{Temp(rt, varying), rt, varying};
    int start = int(prog_.args.size());
    prog_.args.push_back(result.reg);
    for (const Value& a : args) prog_.args.push_back(a.reg);
    Emit(Op::PluginCall, e.loc, -1, CallIndex(key), start, int(args.size() + 1));
    for (auto& [lv, v] : stores) Store(*lv, v, e.loc);
    if (result.reg >= 0) lastResult_ = -1;
    return result;
  }

  Value PluginCall(const Expr& e, const std::vector<Value>& args, BaseType hint) {
    // The prototype comes from the plugin at run time; the result type is
    // taken from the context (float when there is none).
    BaseType rt = hint == BaseType::Void ? BaseType::Float : hint;
    bool varying = false;
    std::string key = "plugin:" + e.text + "(";
    for (const Value& a : args) {
      varying = varying || a.varying;
      key += Describe(a) + (&a == &args.back() ? "" : ",");
    }
    key += std::string(")") + BaseTypeName(rt);
    // The prototype (and so which arguments are outputs) is only known at run
    // time: variables passed to a varying call, or under varying control,
    // get varying storage so per-point outputs have somewhere to go.
    if (varying || varyingDepth_ > 0)
      for (const auto& k : e.kids)
        if (k->kind == Expr::Ident)
          if (const Var* v = Lookup(k->text); v && v->ordinal >= 0 && !Varying(v->reg)) NeedVarying(*v, k->loc, true);
    Value result{Temp(rt, varying), rt, varying};
    int start = int(prog_.args.size());
    prog_.args.push_back(result.reg);
    for (const Value& a : args) prog_.args.push_back(a.reg);
    Emit(Op::PluginCall, e.loc, -1, CallIndex(key), start, int(args.size() + 1));
    return result;
  }

  Value Inline(const FnEntry& f, const Expr& call, size_t fnScopeIndex) {
    const FunctionDef& def = *f.def;
    if (inlining_.count(&def)) Fail(call.loc, "recursive call of '" + def.name + "' (recursion is not allowed)");
    if (inlining_.size() > 64) Fail(call.loc, "functions nested too deeply");
    // Arguments are evaluated in the caller's scope.
    std::vector<Value> args;
    for (size_t k = 0; k < call.kids.size(); ++k) {
      const Param& p = def.params[k];
      Value a = Expression(*call.kids[k], p.type.base);
      if (p.decl.isArray) {
        if (a.arrayLen < 0 || (a.type != p.type.base && !(IsTriple(a.type) && IsTriple(p.type.base))))
          Fail(call.kids[k]->loc, "argument " + std::to_string(k + 1) + " of '" + def.name + "' must be an array of " +
                                      BaseTypeName(p.type.base));
      } else {
        a = Convert(a, p.type.base, call.kids[k]->loc);
      }
      if (p.type.output && !IsLvalue(*call.kids[k]))
        Fail(call.kids[k]->loc, "output argument of '" + def.name + "' must be a variable");
      args.push_back(a);
    }
    // Switch to the definition's environment.
    auto savedScopes = std::move(scopes_);
    auto savedFns = std::move(fnScopes_);
    if (f.env.empty()) {
      scopes_ = {savedScopes[0]};  // top-level functions see the globals
      fnScopes_ = {savedFns[0]};
    } else {
      scopes_ = f.env;
      fnScopes_ = f.fnEnv;
    }
    scopes_.emplace_back();
    fnScopes_.emplace_back();
    inlining_.insert(&def);
    FnCtx ctx;
    ctx.type = def.returnType;
    ctx.name = def.name;
    ctx.baseDepth = varyingDepth_;
    bool failed = false;
    std::vector<std::pair<const Expr*, Var>> copyOut;
    try {
      if (def.returnType != BaseType::Void) {
        Var rv;
        rv.type = def.returnType;
        rv.ordinal = nextOrdinal_++;
        rv.name = def.name + " result";
        rv.reg = NewReg(def.returnType, varyingVars_.count(rv.ordinal) > 0, -1, RegKind::Local, "");
        ctx.result = rv.reg;
        ctx.resultVar = int(resultVars_.size());
        resultVars_.push_back(rv);
      }
      for (size_t k = 0; k < args.size(); ++k) {
        const Param& p = def.params[k];
        if (p.decl.isArray) {
          Var v;
          v.reg = args[k].reg;
          v.type = p.type.base;
          v.arrayLen = args[k].arrayLen;
          v.declared = Varying(args[k].reg) ? Detail::Varying : Detail::Uniform;
          v.name = p.decl.name;
          scopes_.back()[p.decl.name] = v;  // arrays are passed by reference
          if (p.type.output) copyOut.emplace_back(nullptr, v);
          continue;
        }
        DeclType dt = p.type;
        dt.output = false;
        Declarator d;
        d.name = p.decl.name;
        d.loc = p.decl.loc;
        Var v = Declare(dt, d, RegKind::Local);
        StoreVar(v, args[k], p.decl.loc, false);
        if (p.type.output) copyOut.emplace_back(call.kids[k].get(), v);
      }
      // Nothing between the push and the pop may throw (Emit fails on a
      // too-large shader), so fnStack_ stays balanced.
      Emit(Op::FuncBegin, def.loc);
      fnStack_.push_back(ctx);
      try {
        Statement(*def.body);
      } catch (const Failure&) {
        failed = true;
      }
      if (fnStack_.back().extraDepth) --varyingDepth_;
      fnStack_.pop_back();
      Emit(Op::FuncEnd, def.loc);
    } catch (const Failure&) {
      failed = true;
    }
    inlining_.erase(&def);
    scopes_ = std::move(savedScopes);
    fnScopes_ = std::move(savedFns);
    if (failed) throw Failure{};
    for (auto& [lv, v] : copyOut)
      if (lv) Store(*lv, VarValue(v), call.loc);
    if (ctx.result >= 0) return Value{ctx.result, def.returnType, Varying(ctx.result)};
    (void)fnScopeIndex;
    return Value{};
  }

  // ---- assignment ----------------------------------------------------------------
  Value Assign(const Expr& e) {
    const Expr& lhs = *e.kids[0];
    BaseType hint = BaseType::Void;
    bool uniformTarget = false;
    if (lhs.kind == Expr::Ident)
      if (const Var* v = Lookup(lhs.text)) hint = v->type, uniformTarget = v->declared == Detail::Uniform;
    if (lhs.kind == Expr::Index && lhs.kids[0]->kind == Expr::Ident)
      if (const Var* v = Lookup(lhs.kids[0]->text)) hint = v->arrayLen >= 0 ? v->type : BaseType::Float;
    if (e.kids[1]->kind == Expr::ArrayInit) {
      if (e.text != "=" || lhs.kind != Expr::Ident) Fail(e.loc, "an array initialiser needs a plain '=' to an array");
      const Var* v = Lookup(lhs.text);
      if (!v) Fail(lhs.loc, "unknown variable '" + lhs.text + "'");
      Var copy = *v;
      ArrayInitialise(copy, *e.kids[1]);
      return VarValue(copy);
    }
    Value rhs = UniformTargetExpression(*e.kids[1], hint, uniformTarget);
    if (e.text != "=") {
      Value cur = Expression(lhs);
      rhs = Binary(e.text.substr(0, 1), cur, rhs, e.loc);
    }
    return Store(lhs, rhs, e.loc);
  }

  Value StoreVar(const Var& v, Value rhs, const SourceLocation& loc, bool checkContext = true) {
    if (v.arrayLen >= 0) {
      if (rhs.arrayLen < 0) Fail(loc, "cannot assign a " + Describe(rhs) + " to the array '" + v.name + "'");
      if (rhs.type != v.type && !(IsTriple(rhs.type) && IsTriple(v.type)))
        Fail(loc, "cannot assign an array of " + std::string(BaseTypeName(rhs.type)) + " to an array of " + BaseTypeName(v.type));
      if (v.arrayLen > 0 && rhs.arrayLen > 0 && v.arrayLen != rhs.arrayLen)
        Fail(loc, "cannot assign an array of " + std::to_string(rhs.arrayLen) + " to an array of " + std::to_string(v.arrayLen));
    } else {
      rhs = Convert(rhs, v.type, loc);
    }
    bool ctx = checkContext && varyingDepth_ > 0;
    if ((rhs.varying || ctx) && !Varying(v.reg)) NeedVarying(v, loc, !rhs.varying);
    // Write the producing instruction's result straight into the variable.
    if (lastResult_ == rhs.reg && rhs.reg >= 0 && prog_.regs[size_t(rhs.reg)].kind == RegKind::Temp &&
        !prog_.code.empty() && v.arrayLen < 0) {
      Instr& last = prog_.code.back();
      bool sameType = Components(prog_.regs[size_t(rhs.reg)].type) == Components(v.type);
      if (sameType && last.op != Op::Call && last.a == rhs.reg) {
        last.a = v.reg;
        lastResult_ = -1;
        return VarValue(v);
      }
      if (sameType && last.op == Op::Call && prog_.args[size_t(last.c)] == rhs.reg &&
          Varying(v.reg) == Varying(rhs.reg)) {
        prog_.args[size_t(last.c)] = v.reg;
        lastResult_ = -1;
        return VarValue(v);
      }
    }
    if (rhs.reg != v.reg) Emit(Op::Move, loc, v.reg, rhs.reg);
    return VarValue(v);
  }

  Value Store(const Expr& lhs, Value rhs, const SourceLocation& loc) {
    if (lhs.kind == Expr::Ident) {
      const Var* v = Lookup(lhs.text);
      if (!v) Fail(lhs.loc, "unknown variable '" + lhs.text + "'");
      Var copy = *v;
      return StoreVar(copy, rhs, loc);
    }
    if (lhs.kind != Expr::Index) Fail(lhs.loc, "not assignable");
    const Expr& baseE = *lhs.kids[0];
    if (baseE.kind == Expr::Ident) {
      const Var* vp = Lookup(baseE.text);
      if (!vp) Fail(baseE.loc, "unknown variable '" + baseE.text + "'");
      Var v = *vp;
      Value idx = ToFloat(Expression(*lhs.kids[1]), lhs.kids[1]->loc);
      if (v.arrayLen >= 0) {
        CheckConstIndex(idx, v.arrayLen, lhs.kids[1]->loc);
        rhs = Convert(rhs, v.type, loc);
        if ((rhs.varying || idx.varying || varyingDepth_ > 0) && !Varying(v.reg))
          NeedVarying(v, loc, !rhs.varying && !idx.varying);
        Emit(Op::ArraySet, loc, v.reg, idx.reg, rhs.reg);
        return rhs;
      }
      if (IsTriple(v.type)) {
        rhs = Convert(rhs, BaseType::Float, loc);
        if (idx.isConst && !(CData(idx)[0] >= 0 && CData(idx)[0] < 3)) Fail(lhs.kids[1]->loc, "component index must be 0, 1 or 2");
        if ((rhs.varying || idx.varying || varyingDepth_ > 0) && !Varying(v.reg))
          NeedVarying(v, loc, !rhs.varying && !idx.varying);
        Emit(Op::CompSet, loc, v.reg, idx.reg, rhs.reg);
        return rhs;
      }
      Fail(lhs.loc, "cannot index '" + v.name + "'");
    }
    // a[i][k] = x on an array of triples: read the element, set, write back.
    Value elem = Expression(baseE);
    if (!IsTriple(elem.type)) Fail(lhs.loc, "not assignable");
    Value idx = ToFloat(Expression(*lhs.kids[1]), lhs.kids[1]->loc);
    rhs = Convert(rhs, BaseType::Float, loc);
    Value t{Temp(elem.type, true), elem.type, true};
    Emit(Op::Move, loc, t.reg, elem.reg);
    Emit(Op::CompSet, loc, t.reg, idx.reg, rhs.reg);
    Store(baseE, t, loc);
    return rhs;
  }

  void ArrayInitialise(Var& v, const Expr& init) {
    if (v.arrayLen < 0) Fail(init.loc, "'" + v.name + "' is not an array");
    if (v.arrayLen > 0 && int(init.kids.size()) != v.arrayLen)
      Fail(init.loc, "array '" + v.name + "' has " + std::to_string(v.arrayLen) + " elements but the initialiser has " +
                         std::to_string(init.kids.size()));
    std::vector<Value> vals;
    bool allConst = true;
    for (const auto& k : init.kids) {
      Value x = Convert(Expression(*k, v.type), v.type, k->loc);
      allConst = allConst && x.isConst;
      vals.push_back(x);
    }
    if (allConst && v.type != BaseType::String) {
      std::vector<float> data;
      for (auto& x : vals) data.insert(data.end(), CData(x).begin(), CData(x).end());
      Value c = ConstData(v.type, data, int(vals.size()));
      if (varyingDepth_ > 0 && !Varying(v.reg)) NeedVarying(v, init.loc, true);
      Emit(Op::Move, init.loc, v.reg, c.reg);
      return;
    }
    for (size_t k = 0; k < vals.size(); ++k) {
      if ((vals[k].varying || varyingDepth_ > 0) && !Varying(v.reg)) NeedVarying(v, init.loc, !vals[k].varying);
      Emit(Op::ArraySet, init.loc, v.reg, ConstF(float(k)).reg, vals[k].reg);
    }
  }

  void Initialise(Var& v, const Expr& init, const SourceLocation& loc) {
    if (init.kind == Expr::ArrayInit) return ArrayInitialise(v, init);
    Value x = UniformTargetExpression(init, v.type, v.declared == Detail::Uniform);
    StoreVar(v, x, loc);
  }

  // An expression stored to an explicitly uniform variable: random() in it
  // is uniform (one value per grid) rather than varying.
  Value UniformTargetExpression(const Expr& e, BaseType hint, bool uniformTarget) {
    struct Restore {
      bool& flag;
      bool outer;
      ~Restore() { flag = outer; }
    } restore{uniformTarget_, uniformTarget_};
    uniformTarget_ = uniformTarget;
    return Expression(e, hint);
  }

  // ---- statements -----------------------------------------------------------------
  // An error ends its statement only: the next one is compiled, so every
  // error of the shader is reported (diags_ keeps the first few).
  void Statement(const Stmt& s) {
    size_t mark = liveTemps_.size();
    try {
      StatementInner(s);
    } catch (const Failure&) {
    }
    FreeTemps(mark);
  }

  void Body(const Stmt& s, bool varying) {
    if (varying) ++varyingDepth_;
    scopes_.emplace_back();
    fnScopes_.emplace_back();
    Statement(s);
    scopes_.pop_back();
    fnScopes_.pop_back();
    if (varying) --varyingDepth_;
  }

  Value Condition(const Expr& e) {
    Value c = Expression(e);
    if (c.arrayLen >= 0 || c.type != BaseType::Float) Fail(e.loc, "a condition must be a float (relation), not " + Describe(c));
    return c;
  }

  void StatementInner(const Stmt& s) {
    switch (s.kind) {
      case Stmt::Empty: return;
      case Stmt::ExprStmt: Expression(*s.expr); return;
      case Stmt::Block:
        scopes_.emplace_back();
        fnScopes_.emplace_back();
        for (const auto& k : s.body) {
          Statement(*k);
          if (!fnStack_.empty() && fnStack_.back().extraDepth == false && pendingReturnDepth_) {
            pendingReturnDepth_ = false;
            fnStack_.back().extraDepth = true;
            ++varyingDepth_;
          }
        }
        scopes_.pop_back();
        fnScopes_.pop_back();
        return;
      case Stmt::Decl: {
        for (const Declarator& d : s.decls) {
          if (s.type.isExtern) {
            const Var* v = Lookup(d.name);
            if (!v) Fail(d.loc, "extern variable '" + d.name + "' is not defined in an enclosing scope");
            if (v->type != s.type.base && !(IsTriple(v->type) && IsTriple(s.type.base)))
              Fail(d.loc, "extern '" + d.name + "' is declared " + BaseTypeName(s.type.base) + " but is " + BaseTypeName(v->type));
            Var alias = *v;
            scopes_.back()[d.name] = alias;
            continue;
          }
          Var v = Declare(s.type, d, RegKind::Local);
          if (d.init) Initialise(v, *d.init, d.loc);
        }
        return;
      }
      case Stmt::If: {
        Value c = Condition(*s.expr);
        if (c.isConst) {  // constant condition: only the taken branch is compiled
          if (CData(c)[0] != 0) Body(*s.body[0], false);
          else if (s.body.size() > 1) Body(*s.body[1], false);
          return;
        }
        size_t begin = Emit(Op::IfBegin, s.loc, -1, c.reg);
        Body(*s.body[0], c.varying);
        size_t els = Emit(Op::Else, s.loc);
        prog_.code[begin].a = int32_t(els);
        if (s.body.size() > 1) Body(*s.body[1], c.varying);
        size_t end = Emit(Op::IfEnd, s.loc);
        prog_.code[els].a = int32_t(end);
        return;
      }
      case Stmt::While:
      case Stmt::For: {
        scopes_.emplace_back();
        fnScopes_.emplace_back();
        if (s.init) Expression(*s.init);
        int ordinal = nextLoop_++;
        Emit(Op::LoopBegin, s.loc);
        size_t top = prog_.code.size();
        bool loopVarying = varyingLoops_.count(ordinal) > 0;
        if (loopVarying) ++varyingDepth_;
        Value c = s.expr ? Condition(*s.expr) : ConstF(1);
        if (c.varying && !loopVarying) {
          varyingLoops_.insert(ordinal);
          restart = true;
        }
        size_t test = Emit(Op::LoopTest, s.loc, -1, c.reg);
        loops_.push_back(LoopCtx{ordinal, varyingDepth_});
        Body(*s.body[0], false);
        loops_.pop_back();
        Emit(Op::LoopNext, s.loc);
        if (s.step) {
          size_t mark = liveTemps_.size();
          Expression(*s.step);
          FreeTemps(mark);
        }
        Emit(Op::Jmp, s.loc, int32_t(top));
        size_t end = Emit(Op::LoopEnd, s.loc);
        prog_.code[test].a = int32_t(end);
        if (loopVarying) --varyingDepth_;
        scopes_.pop_back();
        fnScopes_.pop_back();
        return;
      }
      case Stmt::Break:
      case Stmt::Continue: {
        if (int(loops_.size()) < s.count)
          Fail(s.loc, std::string(s.kind == Stmt::Break ? "break" : "continue") + " outside a loop");
        const LoopCtx& target = loops_[loops_.size() - size_t(s.count)];
        if (varyingDepth_ > target.baseDepth && target.ordinal >= 0 && !varyingLoops_.count(target.ordinal)) {
          varyingLoops_.insert(target.ordinal);
          restart = true;
        }
        Emit(s.kind == Stmt::Break ? Op::Break : Op::Continue, s.loc, s.count);
        return;
      }
      case Stmt::Return: {
        if (fnStack_.empty()) {
          if (s.expr) Fail(s.loc, "a shader cannot return a value");
          Emit(Op::Return, s.loc);
          return;
        }
        // A copy: the expression may inline calls, which push onto fnStack_.
        const FnCtx f = fnStack_.back();
        if (s.expr) {
          if (f.result < 0) Fail(s.loc, "'" + f.name + "' returns void");
          Value v = Convert(Expression(*s.expr, f.type), f.type, s.loc);
          StoreVar(resultVars_[size_t(f.resultVar)], v, s.loc);
        } else if (f.result >= 0) {
          Fail(s.loc, "'" + f.name + "' must return a " + BaseTypeName(f.type));
        }
        Emit(Op::Return, s.loc);
        if (varyingDepth_ > f.baseDepth) pendingReturnDepth_ = true;
        return;
      }
      case Stmt::Function: {
        FnEntry f{s.function, scopes_, fnScopes_};
        fnScopes_.back()[s.function->name].push_back(std::move(f));
        return;
      }
      case Stmt::Illuminance: return Illuminance(s);
      case Stmt::Illuminate:
      case Stmt::Solar: return LightStatement(s);
      case Stmt::Gather: return Gather(s);
    }
  }

  void Illuminance(const Stmt& s) {
    std::vector<Value> a;
    for (const auto& k : s.args) a.push_back(Expression(*k));
    size_t i = 0;
    int cat = -1, pos = -1, axis = -1, angle = -1;
    if (i < a.size() && a[i].type == BaseType::String) cat = a[i++].reg;
    if (i >= a.size()) Fail(s.loc, "illuminance needs a position");
    pos = Convert(a[i], BaseType::Point, s.args[i]->loc).reg, ++i;
    if (i + 1 < a.size() + 1 && i < a.size() && IsTriple(a[i].type)) {
      if (i + 1 >= a.size()) Fail(s.loc, "illuminance axis needs an angle");
      axis = a[i].reg;
      angle = ToFloat(a[i + 1], s.args[i + 1]->loc).reg;
      i += 2;
    }
    if (i < a.size()) Warn(s.args[i]->loc, "illuminance options are ignored");
    int start = int(prog_.args.size());
    prog_.args.insert(prog_.args.end(), {cat, pos, axis, angle});
    Emit(Op::IllumBegin, s.loc, start);
    size_t next = Emit(Op::IllumNext, s.loc);
    loops_.push_back(LoopCtx{-1, varyingDepth_});
    Body(*s.body[0], true);
    loops_.pop_back();
    Emit(Op::Jmp, s.loc, int32_t(next));
    size_t end = Emit(Op::IllumEnd, s.loc);
    prog_.code[next].a = int32_t(end);
  }

  void LightStatement(const Stmt& s) {
    bool solar = s.kind == Stmt::Solar;
    std::vector<Value> a;
    for (const auto& k : s.args) a.push_back(Expression(*k));
    int from = -1, axis = -1, angle = -1;
    size_t i = 0;
    if (!solar) {
      if (a.empty()) Fail(s.loc, "illuminate needs a position");
      from = Convert(a[0], BaseType::Point, s.args[0]->loc).reg;
      i = 1;
    }
    if (i < a.size()) {
      if (i + 2 != a.size()) Fail(s.loc, std::string(solar ? "solar" : "illuminate") + " takes an axis and an angle");
      axis = Convert(a[i], BaseType::Vector, s.args[i]->loc).reg;
      angle = ToFloat(a[i + 1], s.args[i + 1]->loc).reg;
    }
    int start = int(prog_.args.size());
    prog_.args.insert(prog_.args.end(), {from, axis, angle});
    size_t begin = Emit(solar ? Op::Solar : Op::Illuminate, s.loc, start);
    Body(*s.body[0], true);
    size_t end = Emit(Op::IfEnd, s.loc);
    prog_.code[begin].b = int32_t(end);
  }

  void Gather(const Stmt& s) {
    if (s.args.size() < 5) Fail(s.loc, "gather needs (category, P, direction, angle, samples, ...)");
    std::vector<int> regs;
    auto arg = [&](size_t k, BaseType t) {
      Value v = Expression(*s.args[k], t);
      if (t == BaseType::String && v.type != BaseType::String) Fail(s.args[k]->loc, "gather category must be a string");
      v = Convert(v, t, s.args[k]->loc);
      if (k == 4 && v.varying) Fail(s.args[k]->loc, "gather sample count must be uniform");
      if (k == 3 && v.varying) Fail(s.args[k]->loc, "gather cone angle must be uniform");
      regs.push_back(v.reg);
    };
    arg(0, BaseType::String);
    arg(1, BaseType::Point);
    arg(2, BaseType::Vector);
    arg(3, BaseType::Float);
    arg(4, BaseType::Float);
    if ((s.args.size() - 5) % 2 != 0) Fail(s.loc, "gather options come in (\"name\", value) pairs");
    std::vector<std::pair<const Expr*, Value>> outStores;
    auto storeOutputs = [&]() {
      ++varyingDepth_;
      for (auto& [lv, v] : outStores) Store(*lv, v, lv->loc);
      --varyingDepth_;
    };
    for (size_t k = 5; k + 1 < s.args.size(); k += 2) {
      Value name = Expression(*s.args[k]);
      if (name.type != BaseType::String || !name.isConst) Fail(s.args[k]->loc, "gather option names must be string constants");
      const std::string n = CString(name);  // a copy: prog_.regs grows below
      regs.push_back(name.reg);
      if (n.find(':') != std::string::npos && s.args[k + 1]->kind != Expr::Ident) {
        // An output into an element or component: the host writes a varying
        // register that is stored to the lvalue where the hit/miss code starts.
        const Expr& lv = *s.args[k + 1];
        if (!IsLvalue(lv)) Fail(lv.loc, "gather output '" + n + "' must be a variable, array element or component");
        Value cur = Expression(lv);
        if (cur.arrayLen >= 0) Fail(lv.loc, "gather output '" + n + "' cannot be an array");
        int t = NewReg(cur.type, true, -1, RegKind::Local, "");
        regs.push_back(t);
        outStores.emplace_back(&lv, Value{t, cur.type, true});
      } else if (n.find(':') != std::string::npos) {
        // An output ("ray:direction", "surface:Ci", ...) into a variable: written directly.
        const Expr& lv = *s.args[k + 1];
        const Var* v = Lookup(lv.text);
        if (!v) Fail(lv.loc, "unknown variable '" + lv.text + "'");
        if (v->arrayLen >= 0) Fail(lv.loc, "gather output '" + n + "' cannot be an array");
        if (!Varying(v->reg)) NeedVarying(*v, lv.loc, true);
        regs.push_back(v->reg);
      } else {
        Value x = Expression(*s.args[k + 1]);
        if (x.arrayLen >= 0) Fail(s.args[k + 1]->loc, "gather option values cannot be arrays");
        regs.push_back(x.reg);
      }
    }
    int start = int(prog_.args.size());
    prog_.args.insert(prog_.args.end(), regs.begin(), regs.end());
    Emit(Op::GatherBegin, s.loc, start, int(regs.size()));
    int hit = NewReg(BaseType::Float, true, -1, RegKind::Temp, "");
    size_t next = Emit(Op::GatherNext, s.loc, -1, hit);
    loops_.push_back(LoopCtx{-1, varyingDepth_});
    size_t ifb = Emit(Op::IfBegin, s.loc, -1, hit);
    storeOutputs();
    Body(*s.body[0], true);
    size_t els = Emit(Op::Else, s.loc);
    prog_.code[ifb].a = int32_t(els);
    storeOutputs();
    if (s.body.size() > 1) Body(*s.body[1], true);
    size_t ife = Emit(Op::IfEnd, s.loc);
    prog_.code[els].a = int32_t(ife);
    loops_.pop_back();
    Emit(Op::Jmp, s.loc, int32_t(next));
    size_t end = Emit(Op::GatherEnd, s.loc);
    prog_.code[next].a = int32_t(end);
  }

  const SourceFile& file_;
  const FunctionDef& shader_;
  Diagnostics& diags_;
  std::set<int>& varyingVars_;
  std::set<int>& varyingLoops_;
  Program prog_;
  std::vector<std::map<std::string, Var>> scopes_;
  std::vector<std::map<std::string, std::vector<FnEntry>>> fnScopes_;
  std::map<std::tuple<int, int, std::vector<float>>, int> consts_;
  std::map<std::string, int> strings_;
  std::map<std::pair<int, bool>, std::vector<int>> freeTemps_;
  std::vector<int> liveTemps_;
  bool uniformTarget_ = false;  // compiling the value of an explicitly uniform variable
  std::vector<LoopCtx> loops_;
  std::vector<FnCtx> fnStack_;
  std::vector<Var> resultVars_;
  std::set<const FunctionDef*> inlining_;
  int nextOrdinal_ = 0;
  int nextLoop_ = 0;
  int varyingDepth_ = 0;
  int exprDepth_ = 0;
  int lastResult_ = -1;
  bool pendingReturnDepth_ = false;
};

}  // namespace

namespace {
// Opens the file's plugin directives for their prototypes. Any plugin that
// cannot be opened turns compile-time typing off (with a warning each).
CompilePlugins OpenPlugins(const std::string& fileName, const SourceFile& file, const CompileOptions& options,
                           Diagnostics& diags) {
  CompilePlugins cp;
  if (file.plugins.empty() || !options.readPlugins) return cp;
  std::vector<std::string> path;
  std::string dir = fileName.find('/') == std::string::npos ? "." : fileName.substr(0, fileName.rfind('/'));
  path.push_back(dir.empty() ? "/" : dir);
  path.insert(path.end(), options.pluginPath.begin(), options.pluginPath.end());
  path.insert(path.end(), options.includeDirs.begin(), options.includeDirs.end());
  cp.host = std::make_unique<shadeop::PluginHost>(path);
  cp.found = true;
  for (size_t i = 0; i < file.plugins.size(); ++i) {
    auto p = cp.host->LoadPlugin(file.plugins[i], {});
    if (p) {
      cp.loaded.push_back(*p);
      continue;
    }
    cp.found = false;
    SourceLocation at = i < file.pluginLocs.size() ? file.pluginLocs[i] : SourceLocation{fileName, 0, 0};
    diags.Warning(at, "cannot read plugin prototypes at compile time: " + p.message() +
                          "; result types of plugin calls come from the context");
  }
  return cp;
}
}  // namespace

CompileOutput CompileString(const std::string& fileName, const std::string& text, const CompileOptions& options) {
  CompileOutput out;
  PreprocessOptions pp;
  pp.includeDirs = options.includeDirs;
  pp.defines = options.defines;
  pp.maxIncludeDepth = options.maxIncludeDepth;
  std::vector<Token> toks = Preprocess(fileName, text, pp, out.files, out.diagnostics);
  if (!out.ok()) return out;
  SourceFile file = Parse(toks, out.diagnostics);
  if (!out.ok()) return out;
  if (file.shaders.empty()) {
    out.diagnostics.Error({fileName, 0, 0}, "no shader definition in the file");
    return out;
  }
  CompilePlugins plugins = OpenPlugins(fileName, file, options, out.diagnostics);
  for (const auto& sh : file.shaders) {
    std::set<int> varyingVars, varyingLoops;
    Diagnostics diags;
    Program prog;
    // Uniform/varying inference: rerun until nothing new must become varying
    // (monotone, so it ends after at most one pass per variable and loop).
    for (int pass = 0; pass < 10000; ++pass) {
      diags.Clear();
      Lowerer l(file, *sh, diags, varyingVars, varyingLoops);
      l.plugins = &plugins;
      prog = l.Run();
      if (!l.restart) break;
    }
    out.diagnostics.Append(diags);
    if (!diags.ok()) continue;
    Status v = ValidateProgram(prog, fileName);
    if (!v.ok()) {
      out.diagnostics.Error(sh->loc, "internal compiler error: " + v.message());
      continue;
    }
    out.shaders.push_back(std::move(prog));
  }
  return out;
}

CompileOutput CompileFile(const std::string& path, const CompileOptions& options) {
  // Read whole: a directory, /dev/zero or a FIFO is refused up front.
  std::string why = WhyNotRegularFile(path);
  std::ifstream in(path, std::ios::binary);
  if (why.empty() && !in) why = "cannot open file";
  if (!why.empty()) {
    CompileOutput out;
    out.diagnostics.Error({path, 0, 0}, why);
    return out;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return CompileString(path, ss.str(), options);
}

Expected<Program> CompileShader(const std::string& fileName, const std::string& text, const CompileOptions& options) {
  CompileOutput out = CompileString(fileName, text, options);
  if (!out.ok()) return Error{out.FirstError()};
  if (out.shaders.empty()) return Error{fileName + ": no shader"};
  return std::move(out.shaders[0]);
}

}  // namespace shl::sl
