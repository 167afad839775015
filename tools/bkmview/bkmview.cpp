// bkmview: render one level of a brick map as seen from a camera, voxels as
// little cubes coloured by one channel (like thesis figure D.2).
//   bkmview map.bkm -c unoccluded -level 4 -o level4.png
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "brickmap/brickmap.h"
#include "ptc/ptccamera.h"
#include "tools/common/singledash.h"
#include "tools/common/toolmain.h"
#include "util/imageio.h"
#include "util/parallel.h"

namespace {

using namespace shl;

bool ParseVec3(const std::string& s, DVec3& v) {
  return std::sscanf(s.c_str(), "%lf,%lf,%lf", &v.x, &v.y, &v.z) == 3 && IsFinite(v);
}

// Entry and exit of a ray through an axis-aligned box; false if it misses.
bool Slabs(const DVec3& o, const DVec3& invD, const DVec3& lo, const DVec3& hi, double& t0, double& t1, int& axis) {
  t0 = -std::numeric_limits<double>::infinity();
  t1 = std::numeric_limits<double>::infinity();
  axis = 0;
  for (int a = 0; a < 3; ++a) {
    double n = (lo[a] - o[a]) * invD[a], f = (hi[a] - o[a]) * invD[a];
    if (n > f) std::swap(n, f);
    if (std::isnan(n) || std::isnan(f)) continue;  // parallel ray inside the slab
    if (n > t0) t0 = n, axis = a;
    t1 = std::min(t1, f);
  }
  return t0 <= t1;
}

}  // namespace

int main(int argc, char** argv) {
  Tool tool("bkmview", "Render one level of a brick map from a camera (voxels coloured by a channel)");
  std::string file, channel, output, eyeText, targetText, upText = "0,1,0", rangeText, resolution;
  int level = 0, width = 512, height = 512;
  double fov = kDefaultFovDegrees;
  CLI::App& app = tool.app();
  app.add_option("file", file, "brick map (.bkm)")->required();
  app.add_option("-c,--channel", channel, "channel to show (default: the first)");
  app.add_option("--level", level, "octree level to show (finer levels fall back to the deepest stored)")
      ->capture_default_str()->check(NonNegative());
  app.add_option("-o,--output", output, "image to write (.png, .exr, .tif, ...)")->required();
  // At most 8192 a side: a pixel costs about 30 bytes (value and shade of the
  // hit, the RGB image and the writer's copy), so 8192 x 8192 needs about
  // 2 GB; 16384 x 16384 needed 8.5 GB and minutes.
  app.add_option("--width", width, "image width (at most 8192)")->capture_default_str()->check(CLI::Range(1, 8192));
  app.add_option("--height", height, "image height (at most 8192)")->capture_default_str()->check(CLI::Range(1, 8192));
  app.add_option("--resolution", resolution, "image size WxH (sets --width and --height)");
  // The camera vocabulary of meshtoptc and ptcview; --eye/--target are the old names.
  app.add_option("--look-from,--lookfrom,--eye", eyeText, "camera position x,y,z (default: a three-quarter view of the map)");
  app.add_option("--look-at,--lookat,--target", targetText, "point looked at x,y,z (default: the map's centre)");
  app.add_option("--up", upText, "up direction x,y,z")->capture_default_str();
  app.add_option("--fov", fov, "field of view in degrees (of the shorter side, as RenderMan and ptcview)")->capture_default_str()->check(InRange(1, 170));
  app.add_option("--range", rangeText, "lo,hi of a scalar channel for the colormap (default: what is visible)");
  app.footer("Options also take one dash (-level 3), as in RenderMan's tools.");
  SingleDashArgs args(argc, argv, {"level", "output", "channel", "width", "height", "resolution", "eye", "target", "look-from", "look-at",
                                          "lookfrom", "lookat", "up", "fov", "range"});
  return tool.Run(args.argc(), args.argv(), [&] {
    if (!resolution.empty()) {
      if (app.count("--width") || app.count("--height")) throw UsageError("--resolution excludes --width and --height");
      char x = 0, extra = 0;
      if (std::sscanf(resolution.c_str(), "%d%c%d%c", &width, &x, &height, &extra) != 3 || (x != 'x' && x != 'X') ||
          width < 1 || height < 1 || width > 8192 || height > 8192)
        throw UsageError("--resolution: expected WxH (1..8192 each), got '" + resolution + "'");
    }
    auto map = Require(BrickMap::Open(file));
    const BrickMapInfo& info = map->Info();
    if (info.channels.empty()) throw ToolError(file + ": the brick map has no channels");
    if (channel.empty()) channel = info.channels[0].name;
    const int offset = info.ChannelOffset(channel);
    if (offset < 0) {
      std::string names;
      for (const Channel& c : info.channels) names += (names.empty() ? "" : ", ") + c.name;
      throw UsageError(file + ": no channel '" + channel + "' (channels: " + names + ")");
    }
    ChannelType type = ChannelType::Float;
    for (const Channel& c : info.channels)
      if (c.name == channel) type = c.type;
    if (level >= info.levels)
      std::fprintf(stderr, "bkmview: %s has %d levels; showing the deepest stored (%d)\n", file.c_str(), info.levels,
                   info.levels - 1);
    level = std::min(level, info.levels - 1);
    double lo = 0, hi = 1;
    const bool fixedRange = !rangeText.empty();
    if (fixedRange && (std::sscanf(rangeText.c_str(), "%lf,%lf", &lo, &hi) != 2 || !std::isfinite(lo) ||
                       !std::isfinite(hi) || !(hi > lo)))
      throw UsageError("--range " + rangeText + ": expected lo,hi with lo < hi");

    // Camera.
    const DVec3 centre = info.origin + 0.5 * info.size;
    DVec3 target = centre, up, eye;
    if (!targetText.empty() && !ParseVec3(targetText, target)) throw UsageError("--look-at: expected x,y,z");
    if (!ParseVec3(upText, up) || glm::length(up) == 0) throw UsageError("--up: expected a non-zero x,y,z");
    const double halfFov = fov * kPi / 360.0;
    if (eyeText.empty()) {
      const double radius = info.size * std::sqrt(3.0) / 2;
      eye = target + glm::normalize(DVec3(1.0, 0.8, 1.4)) * (radius / std::sin(halfFov));
    } else if (!ParseVec3(eyeText, eye)) {
      throw UsageError("--look-from: expected x,y,z");
    }
    const DVec3 forward = glm::normalize(target - eye);
    if (!IsFinite(forward)) throw UsageError("--look-from and --look-at must differ");
    DVec3 right = glm::cross(forward, glm::normalize(up));
    if (glm::length(right) < 1e-6) right = glm::cross(forward, std::abs(forward.z) < 0.9 ? DVec3(0, 0, 1) : DVec3(1, 0, 0));
    right = glm::normalize(right);
    const DVec3 camUp = glm::cross(right, forward);
    // fov spans the shorter side (RenderMan's Projection "perspective").
    const double aspect = double(width) / height;
    const double tanHalf = std::tan(halfFov) / std::min(aspect, 1.0);

    // Hierarchical march: an empty voxel at a coarse level is empty at every
    // finer one, so the ray skips it whole.
    // Only the shown channel is kept per pixel (a 16k x 16k image of a
    // 29-float map would otherwise need 31 GB).
    const int stride = info.stride, shown = ChannelTypeSize(type);
    std::vector<float> hitValue(size_t(width) * height * shown, 0.f);
    std::vector<float> shade(size_t(width) * height, -1.f);  // < 0: background
    const DVec3 boxLo = info.origin, boxHi = info.origin + info.size;
    ParallelFor(0, height, 4, [&](int64_t y0, int64_t y1) {
      std::vector<float> values(stride);
      for (int64_t y = y0; y < y1; ++y)
        for (int x = 0; x < width; ++x) {
          const double sx = (2 * (x + 0.5) / width - 1) * tanHalf * aspect;
          const double sy = (1 - 2 * (y + 0.5) / height) * tanHalf;
          const DVec3 d = glm::normalize(forward + sx * right + sy * camUp);
          const DVec3 invD = 1.0 / d;
          double t0, t1;
          int axis;
          if (!Slabs(eye, invD, boxLo, boxHi, t0, t1, axis) || t1 < 0) continue;
          double t = std::max(t0, 0.0);
          for (int step = 0; step < 100000 && t <= t1; ++step) {
            const DVec3 p = glm::clamp(eye + t * d, boxLo, boxHi);
            BrickMap::VoxelHit hit;
            if (!map->FindVoxel(p, level, hit, values.data())) break;
            const double vs = info.VoxelSize(hit.voxelLevel);
            const DVec3 vlo = info.origin + DVec3(hit.voxel) * vs, vhi = vlo + vs;
            double e0, e1;
            int faceAxis;
            Slabs(eye, invD, vlo, vhi, e0, e1, faceAxis);
            if (hit.occupied) {
              const size_t px = size_t(y) * width + x;
              std::copy_n(values.begin() + offset, shown, &hitValue[px * shown]);
              shade[px] = float(0.35 + 0.65 * std::abs(d[faceAxis]));
              break;
            }
            t = std::max(e1, t) + 1e-7 * vs;
          }
        }
    });

    const bool scalar = shown == 1 || type == ChannelType::Matrix;
    if (scalar && !fixedRange) {
      lo = std::numeric_limits<double>::infinity();
      hi = -lo;
      for (size_t px = 0; px < shade.size(); ++px)
        if (shade[px] >= 0) lo = std::min(lo, double(hitValue[px * shown])), hi = std::max(hi, double(hitValue[px * shown]));
      if (!(hi > lo)) hi = lo + 1;
    }
    // A damaged brick met on the way was reported (one line naming the file,
    // byte and brick) and read as empty: the picture would silently miss it,
    // so write none and fail.
    if (tool.errorsReported()) return 1;
    bool visible = false;
    for (float s : shade) visible = visible || s >= 0;
    Image image(width, height, 3, 0.1f);
    for (size_t px = 0; px < shade.size(); ++px) {
      if (shade[px] < 0) continue;
      const float* v = &hitValue[px * shown];
      Vec3 c;
      if (scalar)
        c = Colormap(float(std::clamp((v[0] - lo) / (hi - lo), 0.0, 1.0)));
      else if (type == ChannelType::Color)
        c = glm::clamp(Vec3(v[0], v[1], v[2]), 0.f, 1.f);
      else
        c = glm::clamp(0.5f + 0.5f * Vec3(v[0], v[1], v[2]), 0.f, 1.f);
      c *= shade[px];
      float* dst = &image.pixels[px * 3];
      dst[0] = c.x, dst[1] = c.y, dst[2] = c.z;
    }
    Require(WriteImage(output, image, {.srgbEncode = false}));
    if (!visible)
      std::fprintf(stderr, "bkmview: %s: no voxel of the map is in view; the image shows only the background\n",
                   output.c_str());
    else if (scalar)
      tool.Summary("%s: level %d of %s, channel %s, colormap range %g .. %g\n", output.c_str(), level,
                   file.c_str(), channel.c_str(), lo, hi);
    return 0;
  });
}
