#include "renderer/reyes/frames.h"

#include <algorithm>

#include "renderer/reyes/hider.h"

namespace shl::reyes {

void CollectPhaseTimes(const RenderStats& s, FrameStats& out) {
  auto seconds = [](int64_t ns) { return double(ns) * 1e-9; };
  out.diceSeconds = seconds(s.diceNs);
  out.shadeSeconds = seconds(s.shadeNs);
  out.sampleSeconds = seconds(s.sampleNs);
  out.filterSeconds = seconds(s.filterNs);
  // Dicing and shading happen inside the primitive loop; what is left of it
  // is bounding, culling, splitting (and waiting for a grid another bucket
  // is shading).
  out.splitSeconds = std::max(0.0, seconds(s.processNs - s.diceNs - s.shadeNs - s.sampleNs));
  out.samples = s.samples;
  out.fragments = s.fragments;
}

}  // namespace shl::reyes
