// A compiled shader: registers and grid instructions (the in-memory form of
// a .slx file; docs/slx.md describes the file). The compiler produces it, the
// VM runs it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "renderer/sl/ast.h"
#include "util/error.h"

namespace shl::sl {

inline constexpr int kSlxVersion = 1;

enum class RegKind : uint8_t { Temp, Local, Const, Global, Param };

struct Reg {
  std::string name;  // variable, parameter or global name ("" for temporaries)
  RegKind kind = RegKind::Temp;
  BaseType type = BaseType::Float;
  bool varying = false;
  bool output = false;  // output parameter
  // -1: not an array; 0: array whose length is set at run time (ArrayAlloc,
  // or the bound parameter value); >0: fixed length.
  int arrayLen = -1;
  std::vector<float> init;         // constants / fixed initial values (floats)
  std::vector<std::string> sinit;  // string constants
};

// Instruction set. a is the destination unless noted; operands are register
// indices, jump targets are instruction indices.
#define SHL_SL_OPS(X)                                                                  \
  X(Nop) X(Move) X(FloatToTriple) X(FloatToMatrix)                                     \
  X(AddF) X(SubF) X(MulF) X(DivF) X(NegF)                                              \
  X(AddT) X(SubT) X(MulT) X(DivT) X(NegT) X(MulFT) X(DivTF)                            \
  X(AddM) X(SubM) X(MulM) X(DivM) X(NegM) X(MulFM)                                     \
  X(Dot) X(Cross)                                                                      \
  X(LtF) X(LeF) X(GtF) X(GeF) X(EqF) X(NeF) X(EqT) X(NeT) X(EqM) X(NeM) X(EqS) X(NeS)  \
  X(Not) X(And) X(Or) X(Select)                                                        \
  X(CompGet) X(CompSet) X(ArrayGet) X(ArraySet) X(ArrayAlloc)                          \
  X(Jmp) X(IfBegin) X(Else) X(IfEnd)                                                   \
  X(LoopBegin) X(LoopTest) X(LoopNext) X(LoopEnd) X(Break) X(Continue)                 \
  X(FuncBegin) X(Return) X(FuncEnd)                                                    \
  X(IllumBegin) X(IllumNext) X(IllumEnd) X(Illuminate) X(Solar)                        \
  X(GatherBegin) X(GatherNext) X(GatherEnd)                                            \
  X(ParamInit) X(Call) X(PluginCall)

enum class Op : uint8_t {
#define SHL_SL_ENUM(name) name,
  SHL_SL_OPS(SHL_SL_ENUM)
#undef SHL_SL_ENUM
};
const char* OpName(Op op);
bool OpFromName(const std::string& s, Op& op);

struct Instr {
  Op op = Op::Nop;
  int32_t a = -1, b = -1, c = -1, d = -1;
  int32_t line = 0, column = 0;  // source position for run-time errors
};

struct Program {
  std::string shaderType;  // surface, light, displacement, volume, imager
  std::string name;
  std::string sourceFile;
  std::vector<std::string> plugins;
  std::vector<Reg> regs;
  std::vector<Instr> code;
  std::vector<int32_t> args;        // operand lists of Call/IllumBegin/GatherBegin/...
  std::vector<std::string> calls;   // built-in keys ("normalize(v)v") or plugin names
  std::vector<int32_t> params;      // parameter registers in declaration order

  int FindReg(const std::string& name, RegKind kind) const {
    for (size_t i = 0; i < regs.size(); ++i)
      if (regs[i].kind == kind && regs[i].name == name) return int(i);
    return -1;
  }
};

// .slx text I/O (docs/slx.md). Read validates every index so a damaged file
// gives a one-line error ("file:line: ...") instead of undefined behaviour.
std::string WriteSlx(const Program& p);
Expected<Program> ReadSlx(const std::string& text, const std::string& fileName);
Expected<Program> LoadSlx(const std::string& path);
Status SaveSlx(const Program& p, const std::string& path);
// Whether instruction in reads or writes register reg (its operands and
// operand lists; jump targets and loop depths are not registers).
bool NamesRegister(const Program& p, const Instr& in, int32_t reg);
// Checks every operand of every instruction (used by ReadSlx and the compiler).
Status ValidateProgram(const Program& p, const std::string& where);

}  // namespace shl::sl
