// The image module: OpenImageIO, with the ~260 shared libraries Debian's
// build of it pulls in, lives in a module of its own
// (libshl_oiio_module.so) that shl_imageio loads with dlopen the first time
// an image or texture is touched. Tools that never touch one (`--help`,
// compiling a shader, a point-cloud query) start in milliseconds instead of
// paying ~0.4 s in the dynamic linker before main.
//
// util/imageio.cpp, util/texture.cpp and util/maketexture.cpp are compiled
// into the module only; util/imagemodule.cpp (in shl_imageio) defines the
// same public functions of imageio.h, texture.h and maketexture.h by calling through the table below. A function
// added to those headers gets one line here, one in imagemodule_entry.cpp
// and a forwarding definition in imagemodule.cpp.
//
// Where the module is looked for: util/moduleload.h ($SHL_IMAGE_MODULE
// first).
// When it cannot be loaded, every image read, texture open and write that
// our own writers do not take (util/nativeimagewrite.h) fails with one
// message naming what was tried and why (dlerror).
#pragma once

#include <string>

#include "util/atomicfile.h"
#include "util/imageio.h"
#include "util/maketexture.h"
#include "util/texture.h"
#include "util/texturestats.h"

namespace shl {

// Bumped whenever the table or a type crossing it changes; the entry point's
// name carries it, so a stale module is refused rather than misread.
#define SHL_IMAGE_MODULE_ENTRY "shl_image_module_v5"

struct ImageModule {
  size_t size = sizeof(ImageModule);  // checked by the loader
  decltype(&ReadImage) readImage = nullptr;
  decltype(&WriteImage) writeImage = nullptr;
  decltype(&ReadImageInfo) readImageInfo = nullptr;
  decltype(&TextureFile::Open) openTexture = nullptr;
  decltype(&TextureFile::Lookup) lookupTexture = nullptr;  // member of the module's TextureFile
  decltype(&SetTextureCacheMB) setTextureCacheMB = nullptr;
  decltype(&InvalidateTexture) invalidateTexture = nullptr;
  decltype(&InvalidateAllTextures) invalidateAllTextures = nullptr;
  Status (*makeTexture)(const Image&, const std::string&, const std::string&) = nullptr;
  // util/maketexture.h
  decltype(&TextureFilterName) textureFilterName = nullptr;
  decltype(&CheckTextureMakeOptions) checkTextureMakeOptions = nullptr;
  Status (*makeTextureWith)(const Image&, const std::string&, const TextureMakeOptions&) = nullptr;
  decltype(&MakeTextureFile) makeTextureFile = nullptr;
  decltype(&MakeLatLongEnvironment) makeLatLongEnvironment = nullptr;
  decltype(&MakeLatLongEnvironmentFile) makeLatLongEnvironmentFile = nullptr;
  decltype(&MakeCubeFaceEnvironment) makeCubeFaceEnvironment = nullptr;
  decltype(&MakeCubeFaceEnvironmentFile) makeCubeFaceEnvironmentFile = nullptr;
  decltype(&MakeShadowFile) makeShadowFile = nullptr;
  decltype(&ReadTextureLevel) readTextureLevel = nullptr;
  decltype(&ReadTextureLevelInfo) readTextureLevelInfo = nullptr;
  decltype(&WriteDepthMap) writeDepthMap = nullptr;
  decltype(&ReadDepthMap) readDepthMap = nullptr;
  decltype(&WriteDepthMapViews) writeDepthMapViews = nullptr;
  decltype(&ReadDepthMapViews) readDepthMapViews = nullptr;
  decltype(&TextureCacheStatistics) textureCacheStatistics = nullptr;  // util/texturestats.h
};

// What the host hands the module when loading it.
struct ImageModuleHost {
  size_t size = sizeof(ImageModuleHost);
  TemporaryList temporaries;  // the process's list of temporaries removed on signals
};

// The entry point's type: extern "C" const ImageModule* shl_image_module_v5(const ImageModuleHost*).
using ImageModuleEntry = const ImageModule* (*)(const ImageModuleHost*);

// WriteImage and WriteDepthMap write TIFF and PNG with writers of our own
// (util/nativeimagewrite.h); these always write through OpenImageIO, for
// the tests that compare the two files.
Status WriteImageWithOpenImageIO(const std::string& path, const Image& image, const WriteOptions& options = {});
Status WriteDepthMapWithOpenImageIO(const std::string& path, const DepthMap& map);

// Whether the module has been loaded (without loading it): the texture
// cache calls that need no file skip an unloaded module.
bool ImageModuleLoaded();

}  // namespace shl
