// Displays: exposure, quantization with dither, and the files written
// through util/imageio at the end of a frame.
#pragma once

#include <string>
#include <vector>

#include "renderer/reyes/hider.h"
#include "renderer/reyes/options.h"
#include "util/error.h"

namespace shl::reyes {

struct DisplayTarget {
  std::string path;  // where the file goes
  DisplaySpec spec;
  bool fullFloat = false;  // --- farm: EXR as float (WriteOptions::fullFloat)
};

// The file a display writes: its name, with the extension of its type added
// when the name has none of that type; "framebuffer" writes <stem>.png into
// framebufferDir (there is no window system).
std::string DisplayPath(const DisplaySpec& d, const std::string& framebufferDir);

// Writes image to every display (its output variables laid out as aovs);
// "null" displays write nothing. written receives the paths.
Status WriteDisplays(const std::vector<DisplayTarget>& displays, const Options& options, const FrameImage& image,
                     const AovLayout& aovs, std::vector<std::string>* written);

// Exposure and quantization of one value (c already filtered); x, y, channel
// seed the dither.
float ExposeAndQuantize(float c, const Options& o, const Quantize& q, int x, int y, int channel);

}  // namespace shl::reyes
