// A ShadingHost for the wide-gather tests: answers batched gather loops a
// chunk at a time (GatherBatch) from per-ray rules the test gives: which
// rays hit and the values of the outputs it knows.
#pragma once

#include <string>

#include "renderer/sl/vm.h"

namespace shl::sl {

class ChunkHost : public ShadingHost {
 public:
  bool CanGatherBatch(const GatherQuery&) override { return true; }
  Status GatherBatch(const GatherQuery& q, int first, int count, GatherSamples& out) override {
    const size_t n = size_t(q.n);
    out.first = first, out.count = count;
    out.hit.assign(size_t(count) * n, 0);
    out.outputs.assign(q.options.size(), {});
    out.onMiss.assign(q.options.size(), 0);
    for (int k = 0; k < count; ++k)
      for (size_t i = 0; i < n; ++i) out.hit[size_t(k) * n + i] = q.mask[i] && Hit(int(i), first + k);
    for (size_t j = 0; j < q.options.size(); ++j) {
      const NamedArg& o = q.options[j];
      if (!Gives(o.name)) continue;
      out.onMiss[j] = OnMiss(o.name);
      out.outputs[j].assign(size_t(count) * n * size_t(o.comps), 0.f);
      for (int k = 0; k < count; ++k)
        for (size_t i = 0; i < n; ++i) Output(o.name, int(i), first + k, &out.outputs[j][(size_t(k) * n + i) * size_t(o.comps)]);
    }
    return {};
  }

 protected:
  virtual bool Hit(int point, int sample) const = 0;
  virtual bool Gives(const std::string& name) const = 0;
  // Whether the output has a value on misses too (else only on hits).
  virtual bool OnMiss(const std::string& name) const = 0;
  virtual void Output(const std::string& name, int point, int sample, float* v) const = 0;
};

}  // namespace shl::sl
