// gather() loop bodies run over every sample of a chunk at once: the VM's
// lanes become (sample, point) pairs, sample-major (lane k * n + i is sample
// k of point i), so a grid of 29 points and 256 samples runs each body
// instruction once over 7,424 lanes instead of 256 times over 29 (the fixed
// cost per instruction and per plugin call dominated shBake.sl's pass).
//
// That is only the loop's meaning when no value flows from one sample's
// iteration to the next except through registers the plan keeps narrow
// ("carried": shBake.sl's hits += 1 and shProject(coeffs, ...)): each of
// those may appear in one body instruction only, which then runs sample by
// sample in order (sliced), so every carried register sees exactly the
// sequence of updates the one-sample-at-a-time loop makes. Every other
// register the body writes must be written before it is read in the same
// iteration (a write in an enclosing if-branch, earlier in the body).
// PlanWideGather decides this from the code; anything it cannot prove
// (nested loops, break/continue/return, built-ins that need the grid or
// the renderer, a uniform register carried across samples) keeps the
// sample-by-sample loop.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "renderer/sl/program.h"

namespace shl::sl {

struct WideGatherPlan {
  enum class Kind : uint8_t {
    Filled,     // written by the gather itself (hit flag, outputs): lanes from the traced chunk
    Invariant,  // read only: each sample's lanes copy the point's value
    Private,    // written before read every iteration: lanes start undefined
    Live,       // private and read outside the loop: its last sample's value is kept
  };
  struct Wide {
    int32_t reg;
    Kind kind;
  };
  bool ok = false;
  std::string why;               // when not ok: what kept the sample-by-sample loop
  size_t begin = 0, end = 0;     // the body, [begin, end); end is the Jmp back to GatherNext
  std::vector<Wide> wide;        // the varying registers the body touches, but the carried ones
  std::vector<uint8_t> sliced;   // per body instruction (pc - begin): touches a carried register
  // Per sliced instruction: its wide operands (a lane per sample), whose
  // slices it reads and, where `write`, writes.
  struct Operand {
    int32_t reg;
    bool write;
  };
  std::vector<std::vector<Operand>> sliceOperands;  // per body instruction
  std::vector<int32_t> filled;  // the registers the plan was made for (PlanWideGather's)
};

// Whether batched gather loops may run wide (default on). Process-wide,
// for the tests that compare both ways and for A/B measurements.
void SetWideGatherEnabled(bool on);
bool WideGatherEnabled();

// Whether the plugin call at pc may write its argument k (1 = the first
// after the result): its resolved prototype's `output` parameters. Without
// one, every argument but temporaries and constants counts as written (the
// VM hands those out writeable).
using PluginWrites = std::function<bool(size_t pc, int k)>;

// The plan for the gather loop whose GatherNext is at `gatherNext`; `filled`
// are the registers the gather writes (its hit flag and output variables).
WideGatherPlan PlanWideGather(const Program& p, size_t gatherNext, const std::vector<int32_t>& filled,
                              const PluginWrites& pluginWrites = nullptr);

}  // namespace shl::sl
