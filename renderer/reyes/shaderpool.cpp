#include "renderer/reyes/shaderpool.h"

namespace shl::reyes {

ShaderPool::Lease::~Lease() {
  if (!home_ || !pooled_.shader) return;  // moved from, or not pooled
  const sl::Program* key = &pooled_.shader->program();
  (*home_)[key].push_back(std::move(pooled_));
}

ShaderPool::Lease ShaderPool::Acquire(ShaderPool* pool, std::shared_ptr<const sl::Program> program) {
  if (!pool) return Lease({std::make_unique<sl::Shader>(std::move(program)), false}, nullptr);
  Free& free = pool->free_.local();
  // A pooled instance holds its program, so the program's address names it
  // for as long as the instance is in the list.
  auto it = free.find(program.get());
  if (it != free.end() && !it->second.empty()) {
    Pooled p = std::move(it->second.back());
    it->second.pop_back();
    return Lease(std::move(p), &free);
  }
  return Lease({std::make_unique<sl::Shader>(std::move(program)), false}, &free);
}

}  // namespace shl::reyes
