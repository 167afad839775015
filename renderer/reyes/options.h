// The frame's options (what RIB sets before WorldBegin) and the camera they
// define: camera space -> screen -> raster.
#pragma once

#include <string>
#include <vector>

#include "renderer/reyes/attributes.h"
#include "renderer/reyes/filter.h"
#include "renderer/reyes/xform.h"

namespace shl::reyes {

struct Quantize {
  float one = 255, min = 0, max = 255, dither = 0.5f;  // one == 0: floats
};

struct DisplaySpec {
  std::string name;  // file name as given
  std::string type;  // "file", "tiff", "openexr", "exr", "png", "framebuffer"
  std::string mode;  // "rgb", "rgba", "rgbz", "rgbaz", "a", "z", "az"
  Quantize quantize;
  bool quantizeSet = false;  // "quantize" given on the Display line
};

struct Options {
  int xRes = 640, yRes = 480;
  float pixelAspect = 1;
  float frameAspect = -1;          // < 0: from the format
  bool screenWindowSet = false;
  float screen[4] = {-1, 1, -1, 1};  // left right bottom top
  float crop[4] = {0, 1, 0, 1};      // xmin xmax ymin ymax
  bool perspective = false;
  float fov = 90;
  float hither = 1e-10f, yon = 1e30f;
  int xSamples = 2, ySamples = 2;
  float jitter = 1;  // Hider "hidden" "jitter"
  PixelFilter filter;
  float gain = 1, gamma = 1;
  Quantize colorQuantize, depthQuantize{0, 0, 0, 0};
  std::vector<DisplaySpec> displays;
  int bucketSize[2] = {16, 16};
  int gridSize = 256;
  int eyeSplits = 10;
  std::string shaderPath;  // Option "searchpath" "shader" as given ("" = default)
  Xform cameraFromWorld;

  // --- shade: the imager and the values option() reads
  std::shared_ptr<const ShaderBinding> imager;  // null: none
  std::map<std::string, QueryValue> userOptions;  // "name:param" as the RIB gave them
  float shutter[2] = {0, 0};  // option("Shutter"): the hider's Shutter request sets it

  Options();
};

// Where things land: the screen window, the raster and the crop region.
struct Camera {
  bool perspective = false;
  double focal = 1;  // 1 / tan(fov/2)
  double screen[4] = {-1, 1, -1, 1};
  int xRes = 0, yRes = 0;
  // Pixels rendered: [x0, x1) x [y0, y1) of the full raster.
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  double hither = 1e-10, yon = 1e30;
  // Pixels beyond [x0, x1) x [y0, y1) whose samples reach the image through
  // the pixel filter.
  int margin = 0;

  explicit Camera(const Options& o);
  // Camera-space point to raster (x right, y down) and camera depth z.
  // Perspective points at z <= 0 are not projectable (callers check).
  DVec3 ToRaster(const DVec3& p) const {
    double sx = p.x, sy = p.y;
    if (perspective) {
      sx = focal * p.x / p.z;
      sy = focal * p.y / p.z;
    }
    return {(sx - screen[0]) / (screen[1] - screen[0]) * xRes, (screen[3] - sy) / (screen[3] - screen[2]) * yRes,
            p.z};
  }
  int Width() const { return x1 - x0; }
  int Height() const { return y1 - y0; }
};

}  // namespace shl::reyes
