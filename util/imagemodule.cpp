// shl_imageio's side of the image module (util/imagemodule.h): finds and
// loads libshl_oiio_module.so on first use and forwards the public image
// and texture functions to it.
#include "util/imagemodule.h"

#include "util/moduleload.h"
#include "util/nativeimagewrite.h"
#include "util/nativetexture.h"

#include <dlfcn.h>
#include <link.h>
#include <limits.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <optional>
#include <vector>

#ifndef SHL_IMAGE_MODULE_NAME
#error "SHL_IMAGE_MODULE_NAME, SHL_BUILD_DIR, SHL_BUILD_MODULE_DIR, SHL_INSTALL_MODULE_DIR, SHL_MODULE_DIR_FROM_BINDIR must be defined (util/CMakeLists.txt)"
#endif

namespace shl {
namespace {

namespace fs = std::filesystem;

struct Loaded {
  const ImageModule* module = nullptr;
  std::string error;
};

Loaded Load() {
  Loaded l;
  std::string tried;
  for (const std::string& path : ModuleCandidates(SHL_IMAGE_MODULE_NAME, "SHL_IMAGE_MODULE")) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      tried += (tried.empty() ? "" : ", ") + path;
      continue;
    }
    // RTLD_LOCAL: OpenImageIO's symbols stay out of the global scope.
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = ::dlerror();
      l.error = "cannot load the image module: " + std::string(why ? why : path);
      return l;
    }
    auto entry = reinterpret_cast<ImageModuleEntry>(::dlsym(handle, SHL_IMAGE_MODULE_ENTRY));
    ImageModuleHost host;
    host.temporaries = ProcessTemporaryList();
    const ImageModule* m = entry ? entry(&host) : nullptr;
    if (!m || m->size != sizeof(ImageModule)) {
      l.error = "cannot load the image module: " + path + " is of another version of shlight";
      return l;
    }
    l.module = m;
    return l;
  }
  l.error = "cannot load the image module (OpenImageIO): " + std::string(SHL_IMAGE_MODULE_NAME) +
            " not found (tried " + tried + "; SHL_IMAGE_MODULE names it)";
  return l;
}

std::once_flag gOnce;
Loaded gLoaded;
std::atomic<bool> gLoadedOk{false};

const Loaded& Module() {
  std::call_once(gOnce, [] {
    gLoaded = Load();
    gLoadedOk.store(gLoaded.module != nullptr, std::memory_order_release);
  });
  return gLoaded;
}

// The cache size asked for before the module was loaded, applied when it is.
std::mutex gCacheMutex;
float gPendingCacheMB = -1;

const ImageModule* ForTextures() {
  const ImageModule* m = Module().module;
  static std::once_flag applied;
  if (m)
    std::call_once(applied, [m] {
      std::lock_guard<std::mutex> lock(gCacheMutex);
      if (gPendingCacheMB >= 0) m->setTextureCacheMB(gPendingCacheMB);
    });
  return m;
}

Error Unavailable(const std::string& path) { return Error{path + ": " + Module().error}; }

}  // namespace

bool ImageModuleLoaded() { return gLoadedOk.load(std::memory_order_acquire); }

Expected<Image> ReadImage(const std::string& path) {
  const ImageModule* m = Module().module;
  return m ? m->readImage(path) : Expected<Image>(Unavailable(path));
}

Status WriteImage(const std::string& path, const Image& image, const WriteOptions& options) {
  if (std::optional<Status> s = WriteImageNatively(path, image, options)) return *s;
  return WriteImageWithOpenImageIO(path, image, options);
}

Status WriteImageWithOpenImageIO(const std::string& path, const Image& image, const WriteOptions& options) {
  const ImageModule* m = Module().module;
  return m ? m->writeImage(path, image, options) : Status(Unavailable(path));
}

Expected<ImageInfo> ReadImageInfo(const std::string& path) {
  const ImageModule* m = Module().module;
  return m ? m->readImageInfo(path) : Expected<ImageInfo>(Unavailable(path));
}

// Files shl_imageio reads itself are opened and looked up without the
// module (util/nativetexture.h); everything else goes to OpenImageIO.
Expected<TextureFile> TextureFile::Open(const std::string& path) {
  auto native = detail::OpenNativeTexture(path);
  if (!native) return native.status();
  if (*native) {
    TextureFile f;
    f.path_ = path;
    f.native_ = *native;
    f.channels_ = f.native_->channels;
    f.width_ = f.native_->levels[0].width;
    f.height_ = f.native_->levels[0].height;
    return f;
  }
  const ImageModule* m = ForTextures();
  return m ? m->openTexture(path) : Expected<TextureFile>(Unavailable(path));
}

// Only reached through a TextureFile that Open returned: native, or the
// module is loaded.
bool TextureFile::Lookup(const TextureLookupOptions& opt, float s, float t, float dsdx, float dtdx, float dsdy,
                         float dtdy, int nchannels, float* result) const {
  if (native_) {
    native_->Lookup(opt, s, t, dsdx, dtdx, dsdy, dtdy, nchannels, result);
    return true;
  }
  return (this->*(Module().module->lookupTexture))(opt, s, t, dsdx, dtdx, dsdy, dtdy, nchannels, result);
}

// Until a texture is opened there is no cache to size or forget: these do
// not load the module.
void SetTextureCacheMB(float megabytes) {
  {
    std::lock_guard<std::mutex> lock(gCacheMutex);
    gPendingCacheMB = megabytes;
  }
  if (ImageModuleLoaded()) Module().module->setTextureCacheMB(megabytes);
}

void InvalidateTexture(const std::string& path) {
  detail::ForgetNativeTexture(path);
  if (ImageModuleLoaded()) Module().module->invalidateTexture(path);
}

void InvalidateAllTextures() {
  detail::ForgetAllNativeTextures();
  if (ImageModuleLoaded()) Module().module->invalidateAllTextures();
}

// Nothing to count before the module (and with it the cache) exists.
TextureCacheStats TextureCacheStatistics() {
  TextureCacheStats s = ImageModuleLoaded() ? Module().module->textureCacheStatistics() : TextureCacheStats{};
  const TextureCacheStats n = detail::NativeTextureStatistics();
  s.filesOpened += n.filesOpened, s.tilesRead += n.tilesRead, s.bytesRead += n.bytesRead;
  s.memoryBytes += n.memoryBytes, s.ioSeconds += n.ioSeconds;
  return s;
}

Status MakeTexture(const Image& image, const std::string& path, const std::string& wrap) {
  const ImageModule* m = ForTextures();
  return m ? m->makeTexture(image, path, wrap) : Status(Unavailable(path));
}

Status WriteDepthMap(const std::string& path, const DepthMap& map) {
  if (std::optional<Status> s = WriteDepthMapNatively(path, map)) return *s;
  return WriteDepthMapWithOpenImageIO(path, map);
}

Status WriteDepthMapWithOpenImageIO(const std::string& path, const DepthMap& map) {
  const ImageModule* m = ForTextures();
  return m ? m->writeDepthMap(path, map) : Status(Unavailable(path));
}

Expected<DepthMap> ReadDepthMap(const std::string& path) {
  const ImageModule* m = ForTextures();
  return m ? m->readDepthMap(path) : Expected<DepthMap>(Unavailable(path));
}

Status WriteDepthMapViews(const std::string& path, const std::vector<DepthMap>& views) {
  if (views.size() == 1) return WriteDepthMap(path, views[0]);
  const ImageModule* m = ForTextures();
  return m ? m->writeDepthMapViews(path, views) : Status(Unavailable(path));
}

Expected<std::vector<DepthMap>> ReadDepthMapViews(const std::string& path) {
  const ImageModule* m = ForTextures();
  return m ? m->readDepthMapViews(path) : Expected<std::vector<DepthMap>>(Unavailable(path));
}

// util/maketexture.h
std::string TextureFilterName(std::string_view name) {
  const ImageModule* m = Module().module;
  return m ? m->textureFilterName(name) : std::string();
}

Status CheckTextureMakeOptions(const TextureMakeOptions& options) {
  const ImageModule* m = Module().module;
  return m ? m->checkTextureMakeOptions(options) : Status(Unavailable("texture options"));
}

Status MakeTexture(const Image& image, const std::string& path, const TextureMakeOptions& options) {
  const ImageModule* m = ForTextures();
  return m ? m->makeTextureWith(image, path, options) : Status(Unavailable(path));
}

Status MakeTextureFile(const std::string& picture, const std::string& path, const TextureMakeOptions& options) {
  const ImageModule* m = ForTextures();
  return m ? m->makeTextureFile(picture, path, options) : Status(Unavailable(path));
}

Status MakeLatLongEnvironment(const Image& image, const std::string& path, TextureMakeOptions options) {
  const ImageModule* m = ForTextures();
  return m ? m->makeLatLongEnvironment(image, path, std::move(options)) : Status(Unavailable(path));
}

Status MakeLatLongEnvironmentFile(const std::string& picture, const std::string& path, TextureMakeOptions options) {
  const ImageModule* m = ForTextures();
  return m ? m->makeLatLongEnvironmentFile(picture, path, std::move(options)) : Status(Unavailable(path));
}

Status MakeCubeFaceEnvironment(const std::array<Image, 6>& faces, const std::string& path, float fovDegrees,
                               TextureMakeOptions options) {
  const ImageModule* m = ForTextures();
  return m ? m->makeCubeFaceEnvironment(faces, path, fovDegrees, std::move(options)) : Status(Unavailable(path));
}

Status MakeCubeFaceEnvironmentFile(const std::array<std::string, 6>& faces, const std::string& path,
                                   float fovDegrees, TextureMakeOptions options) {
  const ImageModule* m = ForTextures();
  return m ? m->makeCubeFaceEnvironmentFile(faces, path, fovDegrees, std::move(options)) : Status(Unavailable(path));
}

Status MakeShadowFile(const std::string& picture, const std::string& path) {
  const ImageModule* m = ForTextures();
  return m ? m->makeShadowFile(picture, path) : Status(Unavailable(path));
}

Expected<Image> ReadTextureLevel(const std::string& path, int level) {
  const ImageModule* m = ForTextures();
  return m ? m->readTextureLevel(path, level) : Expected<Image>(Unavailable(path));
}

Expected<std::vector<ImageInfo>> ReadTextureLevelInfo(const std::string& path) {
  const ImageModule* m = ForTextures();
  return m ? m->readTextureLevelInfo(path) : Expected<std::vector<ImageInfo>>(Unavailable(path));
}

}  // namespace shl
