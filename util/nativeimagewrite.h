// Internal to shl_imageio: the image files written by our own writers
// (util/tiffwrite.h, util/pngwrite.h, util/exrwrite.h: OpenEXR in a module
// of its own) instead of the OpenImageIO module, so a
// renderer's display or a tool's PNG costs no OpenImageIO start-up. The
// files are those the module writes for the same request, pixel for pixel
// as OpenImageIO reads them back.
#pragma once

#include <optional>
#include <string>

#include "util/error.h"
#include "util/imageio.h"
#include "util/texture.h"

namespace shl {

// The result of writing path, or nullopt when its format is not one of
// ours (OpenImageIO then writes it): TIFF of any channel count, PNG of
// 1 to 4 channels, and EXR when the EXR module loads and the channel names
// are distinct.
std::optional<Status> WriteImageNatively(const std::string& path, const Image& image, const WriteOptions& options);

// A depth map (TIFF, float, with the camera matrices); nullopt for .exr.
std::optional<Status> WriteDepthMapNatively(const std::string& path, const DepthMap& map);

}  // namespace shl
