#include "util/nativeimagewrite.h"

#include <dlfcn.h>

#include <filesystem>
#include <set>

#include "util/atomicfile.h"
#include "util/exrwrite.h"
#include "util/imagewriteplan.h"
#include "util/moduleload.h"
#include "util/pngwrite.h"
#include "util/stagedwrite.h"
#include "util/tiffwrite.h"

#ifndef SHL_EXR_MODULE_NAME
#error "SHL_EXR_MODULE_NAME must be defined (util/CMakeLists.txt)"
#endif

namespace shl {
namespace {

// The EXR module, loaded on the first EXR write; null when it cannot be
// (OpenImageIO then writes EXR files).
const ExrModule* ExrWriter() {
  static const ExrModule* const module = []() -> const ExrModule* {
    for (const std::string& path : ModuleCandidates(SHL_EXR_MODULE_NAME, "SHL_EXR_MODULE")) {
      std::error_code ec;
      if (!std::filesystem::exists(path, ec)) continue;
      void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) continue;  // a broken copy: the next candidate may load
      auto entry = reinterpret_cast<ExrModuleEntry>(::dlsym(handle, SHL_EXR_MODULE_ENTRY));
      const ExrModule* m = entry ? entry() : nullptr;
      return m && m->size == sizeof(ExrModule) ? m : nullptr;
    }
    return nullptr;
  }();
  return module;
}

std::optional<Status> WriteExrNatively(const std::string& path, const Image& image, const WriteOptions& options) {
  auto plan = PlanImageWrite(path, image, options);
  if (!plan) return plan.status();
  // EXR channels are a set of names: a repeated name is left to OpenImageIO.
  if (std::set<std::string>(plan->channelNames.begin(), plan->channelNames.end()).size() != plan->channelNames.size())
    return std::nullopt;
  const ExrModule* exr = ExrWriter();
  if (!exr) return std::nullopt;
  AtomicFile target;
  if (Status s = target.OpenStaged(path, ".exr"); !s) return s;
  if (Status s = exr->writeExr(target.StagingPath(), image, plan->channelNames, plan->type == SampleType::Half); !s) {
    // The module names the staging file; the user asked for `path`.
    std::string why = s.message();
    const std::string staged = target.StagingPath() + ": ";
    if (why.rfind(staged, 0) == 0) why.erase(0, staged.size());
    return Error{path + ": " + why};
  }
  return target.Commit();
}

}  // namespace

std::optional<Status> WriteImageNatively(const std::string& path, const Image& image, const WriteOptions& options) {
  const std::string ext = detail::LowerExtension(path);
  if (ext == ".exr") return WriteExrNatively(path, image, options);
  if (ext != ".tif" && ext != ".tiff" && ext != ".png") return std::nullopt;
  if (ext == ".png" && (image.channels < 1 || image.channels > 4)) return std::nullopt;  // OpenImageIO says why
  auto plan = PlanImageWrite(path, image, options);
  if (!plan) return plan.status();
  Image prepared;
  const Image* samples = &image;
  if (plan->eightBitFormat) {
    prepared.width = image.width, prepared.height = image.height, prepared.channels = image.channels;
    prepared.pixels = PreparedSamples(*plan, image, options);
    samples = &prepared;
  }
  if (plan->format == ImageFileFormat::Png) {
    PngWriteOptions png;
    png.type = plan->type;
    // PNG's colour types decide alpha, whatever the channels are named
    // (OpenImageIO's PNG writer divides "R G B Z" by Z too: imagewrite_test).
    png.alphaChannel = image.channels == 2 ? 1 : image.channels == 4 ? 3 : -1;
    return WritePng(path, *samples, png);
  }
  TiffWriteOptions tiff;
  tiff.type = plan->type;
  tiff.alphaChannel = plan->alphaChannel;
  return WriteTiff(path, *samples, tiff);
}

std::optional<Status> WriteDepthMapNatively(const std::string& path, const DepthMap& map) {
  if (detail::LowerExtension(path) == ".exr") return std::nullopt;
  const Image& d = map.depth;
  if (d.width <= 0 || d.height <= 0 || d.channels != 1 || d.pixels.size() != size_t(d.width) * d.height)
    return Status(Error{path + ": a depth map needs a non-empty one-channel image"});
  TiffWriteOptions tiff;
  tiff.type = SampleType::Float;
  tiff.depthMatrices = true;
  tiff.worldToCamera = map.worldToCamera;
  tiff.worldToScreen = map.worldToScreen;
  if (Status s = WriteTiff(path, d, tiff); !s) return s;
  InvalidateTexture(path);  // a shadow() of this frame's earlier map must not see the old one
  return Status();
}

}  // namespace shl
