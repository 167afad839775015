// The frame's options (what RIB sets before WorldBegin) and the camera they
// define: camera space -> screen -> raster.
#pragma once

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "renderer/reyes/attributes.h"
#include "renderer/reyes/channels.h"
#include "renderer/reyes/filter.h"
#include "renderer/reyes/xform.h"

namespace shl::reyes {

struct DisplaySpec {
  std::string name;  // file name as given
  std::string type;  // "file", "tiff", "openexr", "exr", "png", "framebuffer"
  std::string mode;  // "rgb", "rgba", "rgbz", "rgbaz", "a", "z", "az"
  Quantize quantize;
  bool quantizeSet = false;  // "quantize" given on the Display line
  // --- hider: the channels the mode names (empty: parsed from mode when written)
  std::vector<OutputChannel> channels;
  bool filterSet = false;  // "filter" / "filterwidth" given: the display's own pixel filter
  PixelFilter filter;
  // --- compat: "float append" [1] on a zfile/shadow display: the frame's
  // depth map is added as one more view of the file (an occlusion map)
  bool append = false;
};

// Hider "hidden" "depthfilter": how a pixel's depth comes from its samples'.
// midpoint: per sample the mean of the two nearest surfaces (FLT_MAX with
// one), then the nearest of those; the classic fix for shadow-map bias.
enum class DepthFilter { Min, Max, Average, Midpoint };

// ClippingPlane in camera space: points with dot(p - point, normal) < 0 go.
struct ClipPlane {
  DVec3 point, normal;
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
  // --- compat: Quantize "name" for an output variable (its channels in
  // every display that names it and does not quantize itself)
  std::map<std::string, Quantize> aovQuantize;
  std::vector<DisplaySpec> displays;
  int bucketSize[2] = {16, 16};
  int gridSize = 256;
  int eyeSplits = 10;
  std::string shaderPath;  // Option "searchpath" "shader" as given ("" = default)
  Xform cameraFromWorld;
  // --- hider: depth filters, Hider "null", ClippingPlane, DisplayChannel
  DepthFilter depthFilter = DepthFilter::Min;
  bool hiderNull = false;  // Hider "null": shade, sample nothing, write no image
  std::vector<ClipPlane> clipPlanes;
  std::map<std::string, ChannelDecl> displayChannels;
  // --- hider: motion blur and depth of field
  float shutter[2] = {0, 0};  // Shutter open close
  float fStop = 0, focalLength = 0, focalDistance = 0;  // DepthOfField (fStop 0: a pinhole)
  // Hider "hidden" "occlusionculling": grids behind the opaque samples of their bucket area are not diced or shaded
  bool occlusionCulling = true;
  bool DepthOfFieldOn() const { return perspective && fStop > 0 && focalLength > 0 && focalDistance > 0; }

  // --- shade: the imager and the values option() reads
  std::shared_ptr<const ShaderBinding> imager;  // null: none
  std::map<std::string, QueryValue> userOptions;  // "name:param" as the RIB gave them

  // --- sweep: RelativeDetail, the factor on every Detail bound's raster area
  float relativeDetail = 1;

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
  // ToRaster with x and y clamped to the raster and its filter margin (plus
  // a pixel), z 0: points far off screen, however far, count as on its
  // border when dicing rates are measured.
  DVec3 ToClampedRaster(const DVec3& p) const {
    const double m = margin + 1.0;
    const DVec3 r = ToRaster(p);
    return {std::clamp(r.x, -m, xRes + m), std::clamp(r.y, -m, yRes + m), 0};
  }
  // The camera-space point at raster (x, y) and depth z (ToRaster undone).
  DVec3 RasterToCamera(double x, double y, double z) const {
    double sx = screen[0] + x / xRes * (screen[1] - screen[0]), sy = screen[3] - y / yRes * (screen[3] - screen[2]);
    if (perspective) sx *= z / focal, sy *= z / focal;
    return {sx, sy, z};
  }
  int Width() const { return x1 - x0; }
  int Height() const { return y1 - y0; }
};

}  // namespace shl::reyes
