// .slx text format (docs/slx.md): writer, reader and validator.
#include <cmath>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "renderer/sl/builtins.h"
#include "renderer/sl/program.h"
#include "util/atomicfile.h"

namespace shl::sl {
namespace {

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\', out += c;
    else if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else out += c;
  }
  return out + "\"";
}

const char* KindName(RegKind k) {
  switch (k) {
    case RegKind::Temp: return "temp";
    case RegKind::Local: return "local";
    case RegKind::Const: return "const";
    case RegKind::Global: return "global";
    case RegKind::Param: return "param";
  }
  return "?";
}

std::string FloatText(float f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", double(f));
  return buf;
}

// Operand roles per instruction, one character per field a, b, c, d:
//   f float reg, t triple reg, m matrix reg, s string reg, a any reg,
//   o optional reg (-1 allowed), j jump target, k count >= 1, A args index,
//   C call index, - unused.
const char* Roles(Op op) {
  switch (op) {
    case Op::Nop: return "----";
    case Op::Move: return "aa--";
    case Op::FloatToTriple: return "tf--";
    case Op::FloatToMatrix: return "mf--";
    case Op::AddF: case Op::SubF: case Op::MulF: case Op::DivF:
    case Op::LtF: case Op::LeF: case Op::GtF: case Op::GeF: case Op::EqF: case Op::NeF:
    case Op::And: case Op::Or: return "fff-";
    case Op::NegF: case Op::Not: return "ff--";
    case Op::AddT: case Op::SubT: case Op::MulT: case Op::DivT: case Op::Cross: return "ttt-";
    case Op::NegT: return "tt--";
    case Op::MulFT: return "tft-";
    case Op::DivTF: return "ttf-";
    case Op::AddM: case Op::SubM: case Op::MulM: case Op::DivM: return "mmm-";
    case Op::NegM: return "mm--";
    case Op::MulFM: return "mfm-";
    case Op::Dot: case Op::EqT: case Op::NeT: return "ftt-";
    case Op::EqM: case Op::NeM: return "fmm-";
    case Op::EqS: case Op::NeS: return "fss-";
    case Op::Select: return "afaa";
    case Op::CompGet: return "ftf-";
    case Op::CompSet: return "tff-";
    case Op::ArrayGet: return "aaf-";
    case Op::ArraySet: return "afa-";
    case Op::ArrayAlloc: return "af--";
    case Op::Jmp: return "j---";
    case Op::IfBegin: return "jf--";
    case Op::Else: return "j---";
    case Op::IfEnd: case Op::LoopBegin: case Op::LoopNext: case Op::LoopEnd:
    case Op::FuncBegin: case Op::Return: case Op::FuncEnd: case Op::IllumEnd:
    case Op::GatherEnd: return "----";
    case Op::LoopTest: return "jf--";
    case Op::Break: case Op::Continue: return "k---";
    case Op::IllumBegin: return "A---";
    case Op::IllumNext: return "j---";
    case Op::Illuminate: case Op::Solar: return "Aj--";
    case Op::GatherBegin: return "Ak--";
    case Op::GatherNext: return "jf--";
    case Op::ParamInit: return "aj--";
    case Op::Call: case Op::PluginCall: return "oCAk";
  }
  return "----";
}

bool TypeFromName(const std::string& s, BaseType& t) {
  for (int i = 0; i <= int(BaseType::Matrix); ++i)
    if (s == BaseTypeName(BaseType(i))) {
      t = BaseType(i);
      return true;
    }
  return false;
}

// Types the VM assumes for the globals it reads itself.
bool GlobalTypeOk(const Reg& r) {
  static const std::map<std::string, BaseType> kTypes = {
      {"P", BaseType::Point}, {"Ps", BaseType::Point}, {"N", BaseType::Normal}, {"Ns", BaseType::Normal},
      {"L", BaseType::Vector}, {"Cl", BaseType::Color}, {"Ol", BaseType::Color},
      {"du", BaseType::Float}, {"dv", BaseType::Float}};
  auto it = kTypes.find(r.name);
  return it == kTypes.end() || (it->second == r.type && r.arrayLen < 0);
}

}  // namespace

Status ValidateProgram(const Program& p, const std::string& where) {
  auto fail = [&](const std::string& what) { return Status(MakeError(where + ": " + what)); };
  const int nregs = int(p.regs.size());
  for (const Reg& r : p.regs) {
    if (r.type == BaseType::Void) return fail("register of type void");
    if (r.arrayLen > (1 << 22)) return fail("array register too long");
    if (r.kind == RegKind::Global && !GlobalTypeOk(r)) return fail("global '" + r.name + "' has the wrong type");
    if (r.type == BaseType::String && r.varying) return fail("varying string register");
  }
  auto reg = [&](int32_t r) -> const Reg* { return r >= 0 && r < nregs ? &p.regs[size_t(r)] : nullptr; };
  auto argsOk = [&](int32_t start, int64_t count) {
    return start >= 0 && count >= 0 && int64_t(start) + count <= int64_t(p.args.size());
  };
  for (size_t pc = 0; pc < p.code.size(); ++pc) {
    const Instr& in = p.code[pc];
    const char* roles = Roles(in.op);
    const int32_t f[4] = {in.a, in.b, in.c, in.d};
    std::string at = "instruction " + std::to_string(pc) + " (" + OpName(in.op) + ")";
    for (int k = 0; k < 4; ++k) {
      char role = roles[k];
      int32_t v = f[k];
      const Reg* r = reg(v);
      switch (role) {
        case 'f': case 't': case 'm': case 's': case 'a':
          if (!r) return fail(at + ": bad register " + std::to_string(v));
          if (role == 'f' && r->type != BaseType::Float) return fail(at + ": operand is not a float");
          if (role == 't' && !IsTriple(r->type)) return fail(at + ": operand is not a triple");
          if (role == 'm' && r->type != BaseType::Matrix) return fail(at + ": operand is not a matrix");
          if (role == 's' && r->type != BaseType::String) return fail(at + ": operand is not a string");
          break;
        case 'o':
          if (v != -1 && !r) return fail(at + ": bad register " + std::to_string(v));
          break;
        case 'j':
          if (v < 0 || size_t(v) > p.code.size()) return fail(at + ": bad jump target");
          break;
        case 'k':
          if (v < 0 || v > (1 << 20)) return fail(at + ": bad count");
          break;
        case 'A':
          if (v < 0 || size_t(v) > p.args.size()) return fail(at + ": bad operand list");
          break;
        case 'C':
          if (v < 0 || size_t(v) >= p.calls.size()) return fail(at + ": bad call index");
          break;
        default: break;
      }
      // Only array instructions, moves and calls take array registers.
      bool arrayOk = in.op == Op::Move || in.op == Op::Call || in.op == Op::PluginCall ||
                     (in.op == Op::ArrayGet && k == 1) || ((in.op == Op::ArraySet || in.op == Op::ArrayAlloc) && k == 0) ||
                     (in.op == Op::ParamInit && k == 0);
      if (r && std::strchr("ftmsa", role) && r->arrayLen >= 0 && !arrayOk)
        return fail(at + ": unexpected array operand");
    }
    auto same = [&](int32_t x, int32_t y) {
      return p.regs[size_t(x)].type == p.regs[size_t(y)].type ||
             (IsTriple(p.regs[size_t(x)].type) && IsTriple(p.regs[size_t(y)].type));
    };
    switch (in.op) {
      case Op::Move:
        if (!same(in.a, in.b) || (p.regs[size_t(in.a)].arrayLen < 0) != (p.regs[size_t(in.b)].arrayLen < 0))
          return fail(at + ": operand types differ");
        break;
      case Op::Select:
        if (!same(in.a, in.c) || !same(in.a, in.d) || p.regs[size_t(in.c)].arrayLen >= 0 || p.regs[size_t(in.d)].arrayLen >= 0)
          return fail(at + ": operand types differ");
        break;
      case Op::ArrayGet:
      case Op::ArraySet: {
        int32_t arr = in.op == Op::ArrayGet ? in.b : in.a, val = in.op == Op::ArrayGet ? in.a : in.c;
        if (p.regs[size_t(arr)].arrayLen < 0 || p.regs[size_t(val)].arrayLen >= 0 || !same(arr, val))
          return fail(at + ": bad array operands");
        break;
      }
      case Op::ArrayAlloc:
        if (p.regs[size_t(in.a)].arrayLen != 0) return fail(at + ": not a run-time sized array");
        break;
      case Op::IllumBegin:
        if (!argsOk(in.a, 4)) return fail(at + ": bad operand list");
        break;
      case Op::Illuminate:
      case Op::Solar:
        if (!argsOk(in.a, 3)) return fail(at + ": bad operand list");
        break;
      case Op::GatherBegin:
        if (!argsOk(in.a, in.b) || in.b < 5) return fail(at + ": bad operand list");
        break;
      case Op::Call:
      case Op::PluginCall:
        if (!argsOk(in.c, in.d) || in.d < 1) return fail(at + ": bad operand list");
        break;
      default: break;
    }
    // Operand lists: every entry a register (or -1 where optional), of the
    // types the instruction reads.
    auto listReg = [&](int32_t start, int k, bool optional, const char* kind) -> bool {
      int32_t r = p.args[size_t(start + k)];
      if (r == -1) return optional;
      const Reg* g = reg(r);
      if (!g || g->arrayLen >= 0) return false;
      if (kind[0] == 't') return IsTriple(g->type);
      if (kind[0] == 'f') return g->type == BaseType::Float;
      if (kind[0] == 's') return g->type == BaseType::String;
      return true;
    };
    if (in.op == Op::IllumBegin &&
        !(listReg(in.a, 0, true, "s") && listReg(in.a, 1, false, "t") && listReg(in.a, 2, true, "t") &&
          listReg(in.a, 3, true, "f")))
      return fail(at + ": bad illuminance operands");
    if ((in.op == Op::Illuminate || in.op == Op::Solar) &&
        !((in.op == Op::Solar || listReg(in.a, 0, false, "t")) && listReg(in.a, 1, true, "t") &&
          listReg(in.a, 2, true, "f")))
      return fail(at + ": bad illuminate operands");
    if (in.op == Op::GatherBegin) {
      if (!(listReg(in.a, 0, false, "s") && listReg(in.a, 1, false, "t") && listReg(in.a, 2, false, "t") &&
            listReg(in.a, 3, false, "f") && listReg(in.a, 4, false, "f")))
        return fail(at + ": bad gather operands");
      for (int k = 5; k < in.b; ++k)
        if (!listReg(in.a, k, false, (k - 5) % 2 == 0 ? "s" : "a")) return fail(at + ": bad gather option");
    }
    if (in.op == Op::Call) {
      const Builtin* b = FindBuiltin(p.calls[size_t(in.b)]);
      if (!b) return fail(at + ": unknown built-in '" + p.calls[size_t(in.b)] + "'");
      int fixed = int(b->params.size());
      int given = in.d - 1;
      if (given < fixed || (!(b->flags & kVariadic) && given != fixed))
        return fail(at + ": wrong number of arguments for " + b->key);
      int32_t res = p.args[size_t(in.c)];
      if (b->ret == BaseType::Void ? res != -1
                                   : !(reg(res) && reg(res)->arrayLen < 0 &&
                                       (reg(res)->type == b->ret || (IsTriple(b->ret) && IsTriple(reg(res)->type)))))
        return fail(at + ": bad result register");
      for (int k = 0; k < given; ++k) {
        const Reg* g = reg(p.args[size_t(in.c + 1 + k)]);
        if (!g) return fail(at + ": bad argument register");
        if (k < fixed) {
          BaseType want = b->params[size_t(k)];
          bool typeOk = g->type == want || (IsTriple(want) && IsTriple(g->type));
          if (!typeOk || (g->arrayLen >= 0) != bool(b->arrays[size_t(k)]))
            return fail(at + ": argument " + std::to_string(k + 1) + " of " + b->name + " has the wrong type");
        } else if (g->arrayLen >= 0) {
          return fail(at + ": array passed as an option value");
        } else if ((k - fixed) % 2 == 0 && g->type != BaseType::String && b->name != "printf" &&
                   b->name != "format" && b->name != "concat") {  // these take plain values
          return fail(at + ": option name is not a string");
        }
      }
    }
  }
  for (int32_t r : p.params)
    if (!reg(r) || p.regs[size_t(r)].kind != RegKind::Param) return fail("bad parameter register");
  return {};
}

std::string WriteSlx(const Program& p) {
  std::ostringstream o;
  o << "slx " << kSlxVersion << "\n";
  o << "shader " << p.shaderType << " " << Quote(p.name) << "\n";
  o << "source " << Quote(p.sourceFile) << "\n";
  for (const auto& s : p.plugins) o << "plugin " << Quote(s) << "\n";
  for (const auto& c : p.calls) o << "call " << Quote(c) << "\n";
  for (const Reg& r : p.regs) {
    o << "reg " << KindName(r.kind) << " " << BaseTypeName(r.type) << " " << (r.varying ? "varying" : "uniform")
      << " " << r.arrayLen << " " << (r.output ? 1 : 0) << " " << Quote(r.name);
    if (!r.init.empty()) {
      o << " f " << r.init.size();
      for (float f : r.init) o << " " << FloatText(f);
    }
    if (!r.sinit.empty()) {
      o << " s " << r.sinit.size();
      for (const auto& s : r.sinit) o << " " << Quote(s);
    }
    o << "\n";
  }
  for (int32_t r : p.params) o << "param " << r << "\n";
  o << "args " << p.args.size();
  for (size_t i = 0; i < p.args.size(); ++i) o << (i % 16 == 0 ? "\n " : " ") << p.args[i];
  o << "\ncode " << p.code.size() << "\n";
  for (const Instr& in : p.code)
    o << OpName(in.op) << " " << in.a << " " << in.b << " " << in.c << " " << in.d << " " << in.line << " "
      << in.column << "\n";
  o << "end\n";
  return o.str();
}

namespace {

// Whitespace-separated words with "quoted strings"; tracks line numbers.
class Words {
 public:
  explicit Words(const std::string& t) : t_(t) {}
  bool Next(std::string& w, bool& quoted) {
    while (i_ < t_.size() && std::isspace(static_cast<unsigned char>(t_[i_]))) {
      if (t_[i_] == '\n') ++line_;
      ++i_;
    }
    if (i_ >= t_.size()) return false;
    w.clear();
    quoted = t_[i_] == '"';
    if (quoted) {
      ++i_;
      while (i_ < t_.size() && t_[i_] != '"') {
        char c = t_[i_++];
        if (c == '\\' && i_ < t_.size()) {
          char e = t_[i_++];
          c = e == 'n' ? '\n' : e == 't' ? '\t' : e;
        }
        if (c == '\n') ++line_;
        w += c;
      }
      if (i_ >= t_.size()) return false;
      ++i_;
      return true;
    }
    while (i_ < t_.size() && !std::isspace(static_cast<unsigned char>(t_[i_]))) w += t_[i_++];
    return true;
  }
  int line() const { return line_; }

 private:
  const std::string& t_;
  size_t i_ = 0;
  int line_ = 1;
};

}  // namespace

Expected<Program> ReadSlx(const std::string& text, const std::string& fileName) {
  Words words(text);
  std::string w;
  bool quoted = false;
  auto err = [&](const std::string& what) {
    return Error{fileName + ":" + std::to_string(words.line()) + ": " + what};
  };
  auto word = [&](std::string& out) { return words.Next(out, quoted); };
  auto integer = [&](int64_t lo, int64_t hi, int64_t& v) {
    std::string s;
    if (!word(s)) return false;
    char* end = nullptr;
    long long x = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || *end || x < lo || x > hi) return false;
    v = x;
    return true;
  };
  Program p;
  int64_t version = 0;
  if (!word(w) || w != "slx" || !integer(0, 1000, version)) return err("not a .slx file");
  if (version != kSlxVersion)
    return err("unsupported .slx version " + std::to_string(version) + " (expected " +
               std::to_string(kSlxVersion) + "; recompile the shader)");
  const int64_t kMax = 1 << 24;
  for (;;) {
    if (!word(w)) return err("unexpected end of file (missing 'end')");
    if (w == "end") break;
    if (w == "shader") {
      if (!word(p.shaderType) || !word(p.name)) return err("bad shader line");
    } else if (w == "source") {
      if (!word(p.sourceFile)) return err("bad source line");
    } else if (w == "plugin") {
      if (!word(w)) return err("bad plugin line");
      p.plugins.push_back(w);
    } else if (w == "call") {
      if (!word(w)) return err("bad call line");
      p.calls.push_back(w);
    } else if (w == "reg") {
      Reg r;
      std::string kind, type, detail;
      int64_t len = 0, out = 0;
      if (!word(kind) || !word(type) || !word(detail) || !integer(-1, 1 << 22, len) || !integer(0, 1, out) ||
          !word(r.name))
        return err("bad reg line");
      if (kind == "temp") r.kind = RegKind::Temp;
      else if (kind == "local") r.kind = RegKind::Local;
      else if (kind == "const") r.kind = RegKind::Const;
      else if (kind == "global") r.kind = RegKind::Global;
      else if (kind == "param") r.kind = RegKind::Param;
      else return err("bad register kind '" + kind + "'");
      if (!TypeFromName(type, r.type) || r.type == BaseType::Void) return err("bad register type '" + type + "'");
      if (detail != "uniform" && detail != "varying") return err("bad register detail '" + detail + "'");
      r.varying = detail == "varying";
      r.arrayLen = int(len);
      r.output = out != 0;
      // Optional initial values until the end of the line.
      int line = words.line();
      for (;;) {
        std::string tag;
        // Peek: initial values start with "f" or "s" on the same line.
        Words probe = words;
        if (!probe.Next(tag, quoted) || probe.line() != line || quoted || (tag != "f" && tag != "s")) break;
        word(tag);
        int64_t count = 0;
        if (!integer(0, 1 << 22, count)) return err("bad initial-value count");
        for (int64_t k = 0; k < count; ++k) {
          if (!word(w)) return err("missing initial value");
          if (tag == "f") {
            char* end = nullptr;
            float f = std::strtof(w.c_str(), &end);
            if (*end) return err("bad number '" + w + "'");
            r.init.push_back(f);
          } else {
            r.sinit.push_back(w);
          }
        }
      }
      if (p.regs.size() >= size_t(kMax)) return err("too many registers");
      p.regs.push_back(std::move(r));
    } else if (w == "param") {
      int64_t r = 0;
      if (!integer(0, kMax, r)) return err("bad param line");
      p.params.push_back(int32_t(r));
    } else if (w == "args") {
      int64_t count = 0;
      if (!integer(0, kMax, count)) return err("bad args count");
      for (int64_t k = 0; k < count; ++k) {
        int64_t v = 0;
        if (!integer(-1, kMax, v)) return err("bad operand list entry");
        p.args.push_back(int32_t(v));
      }
    } else if (w == "code") {
      int64_t count = 0;
      if (!integer(0, kMax, count)) return err("bad code count");
      for (int64_t k = 0; k < count; ++k) {
        Instr in;
        int64_t f[6];
        if (!word(w) || !OpFromName(w, in.op)) return err("unknown instruction '" + w + "'");
        for (int64_t& x : f)
          if (!integer(-1, kMax, x)) return err("bad operand of " + w);
        in.a = int32_t(f[0]), in.b = int32_t(f[1]), in.c = int32_t(f[2]), in.d = int32_t(f[3]);
        in.line = int32_t(f[4]), in.column = int32_t(f[5]);
        p.code.push_back(in);
      }
    } else {
      return err("unknown section '" + w + "'");
    }
  }
  Status v = ValidateProgram(p, fileName);
  if (!v.ok()) return Error{v.message()};
  return p;
}

Expected<Program> LoadSlx(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open"};
  std::stringstream ss;
  ss << in.rdbuf();
  return ReadSlx(ss.str(), path);
}

Status SaveSlx(const Program& p, const std::string& path) {
  AtomicFile f;
  Status s = f.Open(path);
  if (!s.ok()) return s;
  std::string text = WriteSlx(p);
  s = f.Write(text.data(), text.size());
  if (!s.ok()) return s;
  return f.Commit();
}

}  // namespace shl::sl
