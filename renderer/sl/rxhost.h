// Internal: the context rx.h's renderer services (RxNoise, RxAttribute,
// RxTransform ...) answer from. The VM opens a scope around every plugin
// call; outside one the services that need a shader fail (return 1).
#pragma once

#include "renderer/sl/vmstate.h"

namespace shl::sl {

class RxCallScope {
 public:
  explicit RxCallScope(Shader::State& s);
  ~RxCallScope();
  RxCallScope(const RxCallScope&) = delete;
  RxCallScope& operator=(const RxCallScope&) = delete;

 private:
  Shader::State* previous_;
};

}  // namespace shl::sl
