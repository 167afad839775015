// PlanWideGather (gatherwide.h): which registers of a gather loop's body
// may take a lane per sample, and which must stay one per point.
#include "renderer/sl/gatherwide.h"

#include <algorithm>
#include <atomic>
#include <map>

#include "renderer/sl/builtins.h"

namespace shl::sl {
namespace {

struct Use {
  int32_t reg;
  bool read, write;
};

// A built-in whose result depends on nothing but its arguments, point by
// point: no grid topology (derivatives, area), no renderer (lights, rays,
// textures, bake3d), no per-point call counts (random), no output order
// (printf).
bool LaneWiseBuiltin(const Builtin& b) {
  if (b.flags & kNeedsState) return false;
  if ((b.flags & kVariadic) && !(b.flags & kPure)) return false;
  return true;
}

// The registers instruction `in` reads and writes; false when the
// instruction cannot run with samples as lanes.
bool Operands(const Program& p, size_t pc, const PluginWrites& pluginWrites, std::vector<Use>& uses,
              std::string& why) {
  const Instr& in = p.code[pc];
  uses.clear();
  auto use = [&](int32_t r, bool read, bool write) {
    if (r >= 0) uses.push_back({r, read, write});
  };
  switch (in.op) {
    case Op::Nop:
    case Op::Else:
    case Op::IfEnd: return true;
    case Op::Move:
    case Op::FloatToTriple:
    case Op::FloatToMatrix:
    case Op::NegF:
    case Op::NegT:
    case Op::NegM:
    case Op::Not:
      use(in.a, false, true), use(in.b, true, false);
      return true;
    case Op::AddF: case Op::SubF: case Op::MulF: case Op::DivF:
    case Op::AddT: case Op::SubT: case Op::MulT: case Op::DivT: case Op::MulFT: case Op::DivTF:
    case Op::AddM: case Op::SubM: case Op::MulM: case Op::DivM: case Op::MulFM:
    case Op::Dot: case Op::Cross:
    case Op::LtF: case Op::LeF: case Op::GtF: case Op::GeF: case Op::EqF: case Op::NeF:
    case Op::EqT: case Op::NeT: case Op::EqM: case Op::NeM: case Op::EqS: case Op::NeS:
    case Op::And: case Op::Or:
    case Op::CompGet:
    case Op::ArrayGet:
      use(in.a, false, true), use(in.b, true, false), use(in.c, true, false);
      return true;
    case Op::CompSet:
    case Op::ArraySet:  // one component or element: the rest of the value is kept
      use(in.a, true, true), use(in.b, true, false), use(in.c, true, false);
      return true;
    case Op::Select:
      use(in.a, false, true), use(in.b, true, false), use(in.c, true, false), use(in.d, true, false);
      return true;
    case Op::IfBegin: use(in.b, true, false); return true;
    case Op::Call: {
      const Builtin* b = FindBuiltin(p.calls[size_t(in.b)]);
      if (!b || !LaneWiseBuiltin(*b)) {
        why = "built-in '" + p.calls[size_t(in.b)] + "' is not lane-wise";
        return false;
      }
      for (int k = 0; k < in.d; ++k) {
        const int32_t r = p.args[size_t(in.c + k)];
        const bool out = k > 0 && size_t(k - 1) < b->outputs.size() && b->outputs[size_t(k - 1)];
        if (k == 0) use(r, false, true);
        else use(r, true, out);
      }
      return true;
    }
    case Op::PluginCall:
      for (int k = 0; k < in.d; ++k) {
        const int32_t r = p.args[size_t(in.c + k)];
        if (r < 0) continue;
        if (k == 0 && !p.regs[size_t(r)].varying) {
          // A uniform result would be made once over all samples, where the
          // per-sample loop calls the shadeop once a sample.
          why = "a plugin call with a uniform result in the body";
          return false;
        }
        const RegKind kind = p.regs[size_t(r)].kind;
        const bool writeable = kind != RegKind::Temp && kind != RegKind::Const;
        if (k == 0) use(r, false, true);
        else use(r, true, writeable && (!pluginWrites || pluginWrites(pc, k)));
      }
      return true;
    default:
      why = std::string("instruction ") + OpName(in.op) + " in the body";
      return false;
  }
}

std::atomic<bool> gWideGather{true};

bool IsPrefix(const std::vector<int>& a, const std::vector<int>& b) {
  return a.size() <= b.size() && std::equal(a.begin(), a.end(), b.begin());
}

}  // namespace

void SetWideGatherEnabled(bool on) { gWideGather = on; }
bool WideGatherEnabled() { return gWideGather; }

bool NamesRegister(const Program& p, const Instr& in, int32_t reg) {
  auto inArgs = [&](int32_t from, int32_t count) {
    for (int32_t k = 0; k < count; ++k)
      if (from + k >= 0 && size_t(from + k) < p.args.size() && p.args[size_t(from + k)] == reg) return true;
    return false;
  };
  switch (in.op) {
    case Op::Nop: case Op::Jmp: case Op::Else: case Op::IfEnd: case Op::LoopBegin: case Op::LoopNext:
    case Op::LoopEnd: case Op::Break: case Op::Continue: case Op::FuncBegin: case Op::Return:
    case Op::FuncEnd: case Op::IllumNext: case Op::IllumEnd: case Op::GatherEnd:
      return false;  // jump targets and loop depths, no registers
    case Op::IfBegin: case Op::LoopTest: case Op::GatherNext: return in.b == reg;
    case Op::ParamInit: return in.a == reg;
    case Op::Call: case Op::PluginCall: return inArgs(in.c, in.d);
    case Op::GatherBegin: return inArgs(in.a, in.b);
    case Op::IllumBegin: return inArgs(in.a, 4);
    case Op::Illuminate: case Op::Solar: return inArgs(in.a, 3);
    default: return in.a == reg || in.b == reg || in.c == reg || in.d == reg;
  }
}

WideGatherPlan PlanWideGather(const Program& p, size_t gatherNext, const std::vector<int32_t>& filled,
                              const PluginWrites& pluginWrites) {
  WideGatherPlan plan;
  plan.filled = filled;
  const Instr& next = p.code[gatherNext];
  const size_t exit = size_t(next.a);
  if (exit < gatherNext + 2 || exit > p.code.size() || p.code[exit - 1].op != Op::Jmp ||
      size_t(p.code[exit - 1].a) != gatherNext) {
    plan.why = "unexpected loop shape";
    return plan;
  }
  plan.begin = gatherNext + 1, plan.end = exit - 1;

  // Every use of every register in the body, with the if-branches around it
  // (a path of branch ids: a write dominates a later read when its path is
  // a prefix of the read's).
  struct Site {
    size_t pc;
    std::vector<int> path;
    bool read, write;
  };
  std::map<int32_t, std::vector<Site>> sites;
  std::vector<int> path;
  int branches = 0;
  std::vector<Use> uses;
  for (size_t pc = plan.begin; pc < plan.end; ++pc) {
    const Instr& in = p.code[pc];
    if (!Operands(p, pc, pluginWrites, uses, plan.why)) return plan;
    for (const Use& u : uses) sites[u.reg].push_back({pc, path, u.read, u.write});
    if (in.op == Op::IfBegin) path.push_back(++branches);
    else if (in.op == Op::Else && !path.empty()) path.back() = ++branches;
    else if (in.op == Op::IfEnd && !path.empty()) path.pop_back();
  }
  if (!path.empty()) {
    plan.why = "unbalanced if in the body";
    return plan;
  }

  plan.sliced.assign(plan.end - plan.begin, 0);
  // Whether any instruction outside the body names reg.
  auto outsideBody = [&](int32_t reg) {
    for (size_t pc = 0; pc < p.code.size(); ++pc)
      if ((pc < plan.begin || pc >= plan.end) && NamesRegister(p, p.code[pc], reg)) return true;
    return false;
  };

  for (const auto& [reg, list] : sites) {
    const Reg& info = p.regs[size_t(reg)];
    const bool written = std::any_of(list.begin(), list.end(), [](const Site& s) { return s.write; });
    if (std::find(filled.begin(), filled.end(), reg) != filled.end()) {
      if (written) {
        plan.why = "the body assigns a gather output";
        return plan;
      }
      plan.wide.push_back({reg, WideGatherPlan::Kind::Filled});
      continue;
    }
    if (!written) {
      if (info.varying) plan.wide.push_back({reg, WideGatherPlan::Kind::Invariant});
      continue;
    }
    // Private: every read comes after a write in the same or an enclosing branch.
    bool isPrivate = true, topLevelWrite = false;
    for (const Site& r : list) {
      if (r.write && r.path.empty() && !r.read) topLevelWrite = true;
      if (!r.read) continue;
      bool dominated = false;
      for (const Site& w : list)
        if (w.write && !w.read && w.pc < r.pc && IsPrefix(w.path, r.path)) dominated = true;
      if (!dominated) isPrivate = false;
    }
    if (isPrivate) {
      // Globals (Ci, Oi, N, ...) and parameters are read after the shader by
      // the host, and by built-ins that use the shading state, without an
      // instruction naming them: always live.
      const bool hostReads = info.kind == RegKind::Global || info.kind == RegKind::Param;
      if (!info.varying && hostReads) {
        plan.why = "the body assigns a uniform global or parameter";
        return plan;
      }
      if (!info.varying) continue;  // the same value every iteration: computed once
      bool live = info.kind != RegKind::Temp && (hostReads || outsideBody(reg));
      if (live && !topLevelWrite) {
        plan.why = "a variable written in a branch of the body is read after the loop";
        return plan;
      }
      plan.wide.push_back({reg, live ? WideGatherPlan::Kind::Live : WideGatherPlan::Kind::Private});
      continue;
    }
    // Carried from one sample to the next: kept narrow, its one instruction sliced.
    if (!info.varying) {
      plan.why = "a uniform value carried across samples";
      return plan;
    }
    const size_t pc = list.front().pc;
    for (const Site& s : list)
      if (s.pc != pc) {
        plan.why = "a value carried across samples by more than one instruction";
        return plan;
      }
    if (p.code[pc].op == Op::IfBegin) {
      plan.why = "a branch on a carried value";
      return plan;
    }
    plan.sliced[pc - plan.begin] = 1;
  }
  plan.sliceOperands.resize(plan.sliced.size());
  for (size_t pc = plan.begin; pc < plan.end; ++pc) {
    if (!plan.sliced[pc - plan.begin]) continue;
    Operands(p, pc, pluginWrites, uses, plan.why);
    auto& ops = plan.sliceOperands[pc - plan.begin];
    for (const Use& u : uses) {
      const bool wide = std::any_of(plan.wide.begin(), plan.wide.end(),
                                    [&](const WideGatherPlan::Wide& w) { return w.reg == u.reg; });
      if (!wide) continue;
      auto same = std::find_if(ops.begin(), ops.end(), [&](const WideGatherPlan::Operand& o) { return o.reg == u.reg; });
      if (same == ops.end()) ops.push_back({u.reg, u.write});
      else same->write = same->write || u.write;
    }
  }
  plan.why.clear();
  plan.ok = true;
  return plan;
}

}  // namespace shl::sl
