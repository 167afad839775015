// The hider: buckets of pixels rendered independently (in parallel), each
// taking the primitives whose bound reaches it, splitting or dicing them,
// shading the grids and sampling the micropolygons at jittered sample
// positions; per-sample fragment lists sorted by depth and composited by
// opacity; then the pixel filter over the samples, including those of the
// filter's margin beyond the bucket, so bucket edges do not show.
//
// Determinism: sample positions and dither are seeded by the pixel and the
// sample index, and every bucket does the same work whatever thread runs
// it, so images do not depend on the number of threads.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "renderer/reyes/options.h"
#include "renderer/reyes/primitive.h"
#include "renderer/reyes/shading.h"
#include "util/error.h"

namespace shl::reyes {

// The rendered pixels of the crop region: linear RGBA (premultiplied) and
// depth (the nearest sample's camera z, FLT_MAX where nothing was hit).
struct FrameImage {
  int width = 0, height = 0;
  int xOrigin = 0, yOrigin = 0;  // of the crop region in the full raster
  std::vector<float> rgba;       // 4 per pixel
  std::vector<float> z;          // 1 per pixel
  // --- hider: the displays' output variables (FrameShading::aovs), filtered as colour
  int aovComps = 0;
  std::vector<float> aov;  // aovComps per pixel
  // Colour and output variables again through the pixel filter of displays
  // that name their own ("filter", "filterwidth").
  struct Layer {
    PixelFilter filter;
    std::vector<float> rgba, aov;
  };
  std::vector<Layer> layers;
  // The layer of filter f, or nullptr (the frame's PixelFilter).
  const Layer* LayerOf(const PixelFilter& f) const;
};

struct RenderStats {
  std::atomic<int64_t> grids{0}, micropolygons{0}, splits{0}, culled{0}, eyeSplitDrops{0}, shadingErrors{0};
  std::atomic<int64_t> degenerate{0};  // primitives with NaN or infinite points, skipped
  // --- perf: primitives that split into more than kMaxPiecesPerBucket
  // pieces in one bucket; the rest of their pieces there were dropped.
  std::atomic<int64_t> splitDrops{0};
  // --- cli: time per phase (nanoseconds summed over the worker threads;
  // process covers bound, cull, split, dice, shade and sample of the
  // primitives, so bound/split is what is left of it), sample counts, and
  // progress: called with (0, buckets) before the first bucket and
  // (1, buckets) after each (from the worker threads).
  std::atomic<int64_t> processNs{0}, diceNs{0}, shadeNs{0}, sampleNs{0}, filterNs{0};
  std::atomic<int64_t> samples{0}, fragments{0};
  std::function<void(int64_t done, int64_t total)> progress;
  // --- hider: grids culled before dicing, hidden behind opaque samples
  std::atomic<int64_t> occluded{0};
};

// Whether two pixel filters are the same function and widths.
bool SameFilter(const PixelFilter& a, const PixelFilter& b);

// Renders prims (camera-space primitives of one frame) into image; fixes
// their dicing rates on the way. Shading errors are reported (once per
// shader) and the grid is skipped.
void RenderFrame(const Options& options, const FrameShading& shading, std::vector<std::unique_ptr<Primitive>>& prims,
                 FrameImage& image, RenderStats& stats);

}  // namespace shl::reyes
