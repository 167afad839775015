// Shader instances reused across the grids of a frame. Building an
// sl::Shader per grid (its state, its registers, its resolved calls) costs a
// few dozen allocations; a frame of small grids (the 1M-triangle mesh dices
// 642k grids of 2-3 micropolygons) spent much of its time in the allocator.
// Each thread keeps the instances it has finished with, per program, and
// hands them out again after sl::Shader::Reset, which reuses their storage.
#pragma once

#include <memory>
#include <unordered_map>
#include <vector>

#include <tbb/enumerable_thread_specific.h>

#include "renderer/sl/vm.h"

namespace shl::reyes {

class ShaderPool {
  struct Pooled {
    std::unique_ptr<sl::Shader> shader;
    bool pluginsBound = false;  // SetPluginHost done (the frame's plugin host does not change)
  };
  using Free = std::unordered_map<const sl::Program*, std::vector<Pooled>>;

 public:
  // One instance, the caller's until the lease ends; then back to the list
  // of the thread that took it. Nested leases (hit shading inside a
  // surface's trace()) take other instances.
  class Lease {
   public:
    Lease(Lease&&) = default;
    Lease& operator=(Lease&&) = delete;
    ~Lease();
    sl::Shader& shader() { return *pooled_.shader; }
    // Whether SetPluginHost has run on this instance; the caller sets it.
    bool& pluginsBound() { return pooled_.pluginsBound; }

   private:
    friend class ShaderPool;
    Lease(Pooled p, Free* home) : pooled_(std::move(p)), home_(home) {}
    Pooled pooled_;
    Free* home_;  // null: not pooled (dropped at the end)
  };

  // A shader of program: reused when this thread has one free, else new.
  // pool may be null (every lease is then a new instance).
  static Lease Acquire(ShaderPool* pool, std::shared_ptr<const sl::Program> program);

 private:
  tbb::enumerable_thread_specific<Free> free_;
};

}  // namespace shl::reyes
