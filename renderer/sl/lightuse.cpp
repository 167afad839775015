#include "renderer/sl/lightuse.h"

#include <vector>

#include "renderer/sl/builtins.h"

namespace shl::sl {

namespace {

// Registers an instruction reads and writes. Jump targets, loop depths and
// the like are not registers. A register both read and written (CompSet,
// a call's output argument) is in both.
void Operands(const Program& p, const Instr& in, std::vector<int32_t>& reads, std::vector<int32_t>& writes) {
  reads.clear(), writes.clear();
  auto list = [&](int32_t from, int32_t count, std::vector<int32_t>& to) {
    for (int32_t k = 0; k < count; ++k)
      if (from + k >= 0 && size_t(from + k) < p.args.size()) to.push_back(p.args[size_t(from + k)]);
  };
  switch (in.op) {
    case Op::Nop: case Op::Jmp: case Op::Else: case Op::IfEnd: case Op::LoopBegin: case Op::LoopNext:
    case Op::LoopEnd: case Op::Break: case Op::Continue: case Op::FuncBegin: case Op::Return:
    case Op::FuncEnd: case Op::IllumNext: case Op::IllumEnd: case Op::GatherEnd: case Op::ParamInit:
      return;
    case Op::IfBegin: case Op::LoopTest: case Op::GatherNext: reads.push_back(in.b); return;
    case Op::IllumBegin: list(in.a, 4, reads); return;
    case Op::Illuminate: case Op::Solar: list(in.a, 3, reads); return;
    case Op::GatherBegin:  // its inputs and the outputs the loop fills
      list(in.a, in.b, reads), list(in.a, in.b, writes);
      return;
    case Op::Call: {
      const Builtin* b = size_t(in.b) < p.calls.size() ? FindBuiltin(p.calls[size_t(in.b)]) : nullptr;
      for (int32_t k = 0; k < in.d; ++k) {
        if (size_t(in.c + k) >= p.args.size()) break;
        const int32_t r = p.args[size_t(in.c + k)];
        // Unknown built-ins: every argument may be written; so may the
        // ("name", value) options past a variadic call's fixed parameters
        // (texture3d channels, occlusion's "environmentcolor").
        const size_t fixed = b ? b->outputs.size() : 0;
        const bool out = k == 0 || !b || (size_t(k - 1) < fixed ? bool(b->outputs[size_t(k - 1)]) : (b->flags & kVariadic) != 0);
        if (k > 0) reads.push_back(r);
        if (out) writes.push_back(r);
      }
      return;
    }
    case Op::PluginCall:  // a shadeop may write any argument
      list(in.c, in.d, reads), list(in.c, in.d, writes);
      return;
    case Op::CompSet: case Op::ArraySet:  // one component or element: the rest is kept
      reads.push_back(in.a), writes.push_back(in.a), reads.push_back(in.b), reads.push_back(in.c);
      return;
    default:  // a = f(b, c, d)
      writes.push_back(in.a), reads.push_back(in.b), reads.push_back(in.c), reads.push_back(in.d);
      return;
  }
}

bool ReadsLights(const Builtin& b) {
  return b.name == "ambient" || b.name == "diffuse" || b.name == "specular" || b.name == "phong" ||
         b.name == "lightsource";
}
// Calls whose inputs matter whatever their results feed (shadeop plugins
// too: see PluginCall below).
bool HasEffects(const Builtin& b) { return b.name == "bake3d" || b.name == "printf"; }

}  // namespace

bool OutputDependsOnLights(const Program& p, const std::string& output) {
  const int out = p.FindReg(output, RegKind::Global);
  if (out < 0) return false;
  const size_t regs = p.regs.size();
  std::vector<uint8_t> needed(regs, 0);  // registers whose values reach the output
  auto need = [&](int32_t r) {
    if (r < 0 || size_t(r) >= regs || needed[size_t(r)]) return false;
    needed[size_t(r)] = 1;
    return true;
  };
  need(out);

  // Instructions inside an illuminance loop's body run once per light, under
  // the light's mask.
  std::vector<uint8_t> inLightLoop(p.code.size(), 0);
  for (size_t pc = 0; pc < p.code.size(); ++pc)
    if (p.code[pc].op == Op::IllumNext)
      for (size_t k = pc + 1; k < size_t(p.code[pc].a) && k < p.code.size(); ++k) inLightLoop[k] = 1;

  std::vector<int32_t> reads, writes;
  for (size_t pc = 0; pc < p.code.size(); ++pc) {
    const Instr& in = p.code[pc];
    Operands(p, in, reads, writes);
    // Conditions steer every write under them; a return, break or continue
    // in a light loop takes the lit points out of what follows it (break 2
    // leaves an enclosing loop), with no condition register to follow.
    if (in.op == Op::IfBegin || in.op == Op::LoopTest || in.op == Op::GatherNext)
      for (int32_t r : reads) need(r);
    if (inLightLoop[pc] && (in.op == Op::Return || in.op == Op::Break || in.op == Op::Continue)) return true;
    // A shadeop may have effects (files, its own state) whatever its
    // results feed: its inputs are taken as needed.
    if (in.op == Op::PluginCall)
      for (int32_t r : reads) need(r);
    if (in.op == Op::Call && size_t(in.b) < p.calls.size()) {
      const Builtin* b = FindBuiltin(p.calls[size_t(in.b)]);
      if (b && HasEffects(*b))
        for (int32_t r : reads) need(r);
      if (b && b->name == "random" && inLightLoop[pc]) return true;
    }
  }
  // Every register written by an instruction whose result is needed makes
  // its inputs needed, until nothing changes; a needed value coming from a
  // light (a light call, or any write inside a light loop) is the answer.
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t pc = 0; pc < p.code.size(); ++pc) {
      const Instr& in = p.code[pc];
      Operands(p, in, reads, writes);
      bool feeds = false;
      for (int32_t r : writes) feeds = feeds || (r >= 0 && size_t(r) < regs && needed[size_t(r)]);
      if (!feeds) continue;
      if (inLightLoop[pc] || in.op == Op::IllumBegin) return true;
      if (in.op == Op::Call && size_t(in.b) < p.calls.size())
        if (const Builtin* b = FindBuiltin(p.calls[size_t(in.b)]); !b || ReadsLights(*b)) return true;
      for (int32_t r : reads) changed = need(r) || changed;
    }
  }
  // L, Cl, Ol read anywhere (outside a light loop they hold the last light's).
  for (const char* light : {"L", "Cl", "Ol"})
    if (const int r = p.FindReg(light, RegKind::Global); r >= 0 && needed[size_t(r)]) return true;
  return false;
}

}  // namespace shl::sl
