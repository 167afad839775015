// Internal to shl_imageio: writes an image file through OpenImageIO under a
// staged name with the right extension (OpenImageIO picks the format from
// it), which AtomicFile then renames onto the target, so a failed write
// never leaves half a file under the final name.
#pragma once

#include <cctype>
#include <filesystem>
#include <string>

#include "util/atomicfile.h"
#include "util/error.h"
#include "util/texture.h"

namespace shl::detail {

inline std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// Texture files keep their RenderMan names (.tx, .tex, .shd, .env, ...) but
// are TIFF inside, unless the name says OpenEXR.
inline std::string StagingExtension(const std::string& path) {
  std::string ext = LowerExtension(path);
  return ext == ".exr" || ext == ".tif" || ext == ".tiff" ? ext : ".tif";
}

// write(stagingPath) produces the file; on success it replaces path and the
// texture cache forgets what it knew about path.
template <typename WriteFn>
Status WriteStaged(const std::string& path, WriteFn&& write) {
  AtomicFile target;
  if (Status s = target.OpenStaged(path, StagingExtension(path)); !s) return s;
  if (Status s = write(target.StagingPath()); !s) return s;
  if (Status s = target.Commit(); !s) return s;
  InvalidateTexture(path);
  return {};
}

}  // namespace shl::detail
