#include "renderer/reyes/lightuse.h"

#include "renderer/sl/lightuse.h"

namespace shl::reyes {

bool OpacityLightUse::NeedsLights(const sl::Program& program) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = known_.find(&program);
  if (it == known_.end()) it = known_.emplace(&program, sl::OutputDependsOnLights(program, "Oi")).first;
  return it->second;
}

}  // namespace shl::reyes
