// The image module's one exported symbol (everything else in the module is
// hidden, so its copies of shl functions never meet the host's).
#include "util/imagemodule.h"

extern "C" __attribute__((visibility("default"))) const shl::ImageModule* shl_image_module_v5(
    const shl::ImageModuleHost* host) {
  using namespace shl;
  if (!host || host->size != sizeof(ImageModuleHost)) return nullptr;
  // Before anything is written: temporaries go in the host's list.
  UseTemporaryList(host->temporaries);
  static const ImageModule table = [] {
    ImageModule t;
    t.readImage = &ReadImage;
    t.writeImage = &WriteImage;
    t.readImageInfo = &ReadImageInfo;
    t.openTexture = &TextureFile::Open;
    t.lookupTexture = &TextureFile::Lookup;
    t.setTextureCacheMB = &SetTextureCacheMB;
    t.invalidateTexture = &InvalidateTexture;
    t.invalidateAllTextures = &InvalidateAllTextures;
    t.makeTexture = &MakeTexture;
    t.textureFilterName = &TextureFilterName;
    t.checkTextureMakeOptions = &CheckTextureMakeOptions;
    t.makeTextureWith = &MakeTexture;
    t.makeTextureFile = &MakeTextureFile;
    t.makeLatLongEnvironment = &MakeLatLongEnvironment;
    t.makeLatLongEnvironmentFile = &MakeLatLongEnvironmentFile;
    t.makeCubeFaceEnvironment = &MakeCubeFaceEnvironment;
    t.makeCubeFaceEnvironmentFile = &MakeCubeFaceEnvironmentFile;
    t.makeShadowFile = &MakeShadowFile;
    t.readTextureLevel = &ReadTextureLevel;
    t.readTextureLevelInfo = &ReadTextureLevelInfo;
    t.writeDepthMap = &WriteDepthMap;
    t.readDepthMap = &ReadDepthMap;
    t.writeDepthMapViews = &WriteDepthMapViews;
    t.readDepthMapViews = &ReadDepthMapViews;
    t.textureCacheStatistics = &TextureCacheStatistics;
    return t;
  }();
  return &table;
}
