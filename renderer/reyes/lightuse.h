// --- lights: whether a surface's opacity needs its lights, per program.
// A transmission ray's hit is shaded for its Oi alone; a surface whose Oi
// cannot depend on the lights (sl/lightuse.h: matte, plastic, ...) is run
// there without them, so N shadowing lights cost N shadow rays a point,
// not N more for every hit of each.
#pragma once

#include <mutex>
#include <unordered_map>

#include "renderer/sl/program.h"

namespace shl::reyes {

class OpacityLightUse {
 public:
  // sl::OutputDependsOnLights(program, "Oi"), found once per program of the
  // frame (the programs outlive the frame's shading).
  bool NeedsLights(const sl::Program& program);

 private:
  std::mutex mutex_;
  std::unordered_map<const sl::Program*, bool> known_;
};

}  // namespace shl::reyes
