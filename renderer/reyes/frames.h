// What the command line asks of the frames of a RIB: which to render
// (--frames A-B), RIB options to override (-D name=value), end-of-frame
// statistics (--stats, Option "statistics" "endofframe") and progress.
#pragma once

#include <chrono>
#include <climits>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "renderer/ri/params.h"

namespace shl::reyes {

struct RenderStats;

struct FrameSelection {
  // Frames numbered first..last by FrameBegin are rendered, the others
  // skipped (their geometry is not even kept). A world outside any
  // FrameBegin/FrameEnd is always rendered.
  int first = INT_MIN, last = INT_MAX;
  bool Selects(int frame, bool inFrameBlock) const { return !inFrameBlock || (frame >= first && frame <= last); }
};

// One RIB option set from outside the file, applied after the file's own
// options (so it wins; see Renderer::ApplyOptionOverrides for when): Option
// name params.
struct OptionOverride {
  std::string name;
  ri::ParamList params;
};

// The statistics of one frame (FrameReport::stats).
struct FrameStats {
  // Wall seconds: reading the RIB (and loading shaders) up to WorldEnd, the
  // hider, writing the displays.
  double parseSeconds = 0, renderSeconds = 0, writeSeconds = 0;
  // Seconds summed over the worker threads, per phase of the hider.
  double splitSeconds = 0, diceSeconds = 0, shadeSeconds = 0, sampleSeconds = 0, filterSeconds = 0;
  int64_t samples = 0;    // sample positions computed (buckets with their filter margins)
  int64_t fragments = 0;  // surface samples kept in the buckets' depth lists
  int64_t peakBytes = 0;  // the process's peak resident memory at the frame's end
  int endOfFrame = 0;     // Option "statistics" "endofframe" level of the frame
  // --- ray: the ray-tracing scene (0 when the frame traced nothing)
  double rayBuildSeconds = 0;
  int64_t rayTriangles = 0, rayBytes = 0, rays = 0;
  int64_t rayInstances = 0, rayPrototypes = 0;  // --- visinst: ObjectInstance as Embree instances
  // --- features: the texture cache during the frame (files first opened,
  // tiles and bytes read, read time) and what it holds at its end
  int64_t textureFiles = 0, textureTiles = 0, textureBytesRead = 0, textureMemory = 0;
  double textureSeconds = 0;
};

// The phase times of stats (and its sample counts) into out.
void CollectPhaseTimes(const RenderStats& stats, FrameStats& out);

}  // namespace shl::reyes
