// The imager shader (RiImager): runs on the filtered pixels of the frame,
// before exposure and quantization, with Ci the pixel's (premultiplied)
// colour, Oi and alpha its coverage, P its raster position.
#pragma once

#include "renderer/reyes/attributes.h"
#include "renderer/reyes/hider.h"
#include "renderer/reyes/shading.h"
#include "util/error.h"

namespace shl::reyes {

// Runs the imager over image, a band of rows at a time (each band one grid,
// so Du/Dv work along rows and columns); the pixels take its Ci and alpha.
Status RunImager(const ShaderBinding& imager, const FrameShading& frame, FrameImage& image);

}  // namespace shl::reyes
