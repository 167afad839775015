// ptcview: render one channel of a point cloud to an image, as seen from the
// cloud's own camera (world2eye / world2ndc / format) or from a given view.
// Each point is an oriented disk of its radius, ray-cast per pixel against a
// z-buffer, while the file streams (memory grows with the image, not the
// cloud). Scalars go through a colormap, colours are shown as colours,
// vectors/normals as 0.5 + 0.5 v, and "-c coeffs" shows every coeff_NN
// channel as a grid (thesis appendix D.1).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <regex>
#include <string>
#include <vector>

#include "ptc/ptccamera.h"
#include "ptc/ptcfile.h"
#include "tools/common/toolmain.h"
#include "util/imageio.h"
#include "util/parallel.h"
#include "util/progress.h"

namespace {

using namespace shl;

// The largest image: 8192 pixels a side and 64 Mpixels in all, for the
// rendered view and for the composed image (a coefficient grid). A pixel
// costs about 64 bytes (ray, depth and value of the view; the RGBA image and
// the writer's copy), so the largest image takes 4.3 GB (measured) and 23 s
// of CPU; 16384 x 16384 needed 17 GB and minutes.
constexpr int kMaxSide = 8192;
constexpr int64_t kMaxPixels = int64_t(kMaxSide) * kMaxSide;

// What one rendered pixel holds: the nearest disk's depth and channel values.
struct Frame {
  int width = 0, height = 0, floats = 0;
  std::vector<float> depth;   // +inf where nothing was hit
  std::vector<float> values;  // floats per pixel
  std::vector<Vec3> origins, directions;
  // Skip disks whose normal faces away from the pixel's ray: on closed
  // surfaces they belong to the far side, and at thin parts and silhouettes
  // they can win the depth test against the near side's disks.
  bool cullBackfacing = false;

  Frame(const PtcCamera& cam, int nf) : width(cam.width), height(cam.height), floats(nf) {
    const size_t n = size_t(width) * height;
    depth.assign(n, std::numeric_limits<float>::infinity());
    values.assign(n * size_t(nf), 0.f);
    origins.resize(n);
    directions.resize(n);
    std::atomic<int64_t> unmapped{-1};  // a pixel the camera cannot map, if any
    ParallelFor(0, height, 8, [&](int64_t y0, int64_t y1) {
      for (int64_t y = y0; y < y1; ++y)
        for (int x = 0; x < width; ++x) {
          DVec3 o, d;
          if (!cam.Ray(x + 0.5, y + 0.5, o, d)) {
            const int64_t i = y * width + x;  // keep the first, whatever the threads
            for (int64_t seen = unmapped.load(); (seen < 0 || i < seen) && !unmapped.compare_exchange_weak(seen, i);) {
            }
          }
          origins[size_t(y) * width + x] = Vec3(o);
          directions[size_t(y) * width + x] = Vec3(d);
        }
    });
    if (const int64_t i = unmapped.load(); i >= 0)
      throw ToolError("the camera cannot map pixel " + std::to_string(i % width) + "," + std::to_string(i / width) +
                      " to a ray");
  }

  void Splat(const PtcCamera& cam, const Vec3& c, Vec3 n, float r, const float* vals) {
    DVec3 center;
    if (!cam.Project(DVec3(c), center)) return;
    double x0 = center.x, x1 = center.x, y0 = center.y, y1 = center.y;
    bool whole = false;
    for (int k = 0; k < 8 && r > 0; ++k) {
      const DVec3 corner = DVec3(c) + double(r) * DVec3(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
      DVec3 p;
      if (!cam.Project(corner, p)) {
        whole = true;  // the disk straddles the eye plane
        break;
      }
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    }
    int ix0 = whole ? 0 : int(std::floor(x0)), ix1 = whole ? width - 1 : int(std::floor(x1));
    int iy0 = whole ? 0 : int(std::floor(y0)), iy1 = whole ? height - 1 : int(std::floor(y1));
    ix0 = std::max(ix0, 0), iy0 = std::max(iy0, 0), ix1 = std::min(ix1, width - 1), iy1 = std::min(iy1, height - 1);
    const bool noNormal = glm::dot(n, n) == 0;
    for (int y = iy0; y <= iy1; ++y)
      for (int x = ix0; x <= ix1; ++x) {
        const size_t i = size_t(y) * width + x;
        const Vec3& o = origins[i];
        const Vec3& d = directions[i];
        float t;
        if (r <= 0) {
          // A point without extent covers the pixel its centre falls in.
          if (x != int(std::floor(center.x)) || y != int(std::floor(center.y))) continue;
          t = glm::dot(c - o, d);
        } else {
          const Vec3 nn = noNormal ? -d : n;  // no normal: a disk facing the camera
          const float denom = glm::dot(d, nn);
          if (std::abs(denom) < 1e-8f) continue;
          if (cullBackfacing && !noNormal && denom > 0) continue;
          t = glm::dot(c - o, nn) / denom;
          const Vec3 h = o + t * d - c;
          if (glm::dot(h, h) > r * r) continue;
        }
        if (!(t > 0) || t >= depth[i]) continue;
        depth[i] = t;
        std::copy(vals, vals + floats, values.begin() + i * floats);
      }
  }
};

enum class Show { Scalar, Colour, Direction, Point };

void Range(const Frame& f, int component, float& lo, float& hi) {
  lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (size_t i = 0; i < f.depth.size(); ++i)
    if (std::isfinite(f.depth[i])) {
      const float v = f.values[i * f.floats + component];
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  if (!(lo <= hi)) lo = 0, hi = 1;
}

// The default exposure of a colour channel: values up to 1 are shown as they
// are; HDR values (a relit irradiance) are scaled so that the 99th percentile
// of the visible pixels' largest component lands at white.
double AutoExposure(const Frame& f) {
  std::vector<float> peaks;
  for (size_t i = 0; i < f.depth.size(); ++i)
    if (std::isfinite(f.depth[i])) {
      const float* v = &f.values[i * f.floats];
      const float peak = std::max({v[0], v[1], v[2]});
      if (std::isfinite(peak)) peaks.push_back(peak);
    }
  if (peaks.empty()) return 0;
  const size_t k = std::min(peaks.size() - 1, size_t(0.99 * double(peaks.size())));
  std::nth_element(peaks.begin(), peaks.begin() + std::ptrdiff_t(k), peaks.end());
  const double p99 = peaks[k];
  return p99 > 1 ? -std::log2(p99) : 0;
}

}  // namespace

int main(int argc, char** argv) {
  shl::Tool tool("ptcview", "Render a channel of a point cloud to an image (PNG, EXR, ...)");
  std::string file, channel, output, size;
  std::vector<double> from, at, up{0, 1, 0}, range;
  bool cullBackfacing = false;
  double fov = kDefaultFovDegrees;
  auto& app = tool.app();
  app.add_option("file", file, "point cloud")->required();
  app.add_option("-c,--channel", channel,
                 "channel to show (default: the first); 'coeffs' shows every coeff_NN channel as a grid");
  app.add_option("-o,--output", output, "image to write (.png, .exr, .tif, .hdr, .jpg)")->required();
  app.add_option("--resolution,--size", size, "image size WxH, each at most 8192 and 64 Mpixels in all, a coefficient grid included (default: the cloud's format, or 512x512)");
  app.add_option("--look-from,--lookfrom,--eye", from, "camera position x,y,z (default: the cloud's own camera)")
      ->expected(3)->delimiter(',')->check(Finite());
  app.add_option("--look-at,--lookat,--target", at, "point looked at x,y,z (default: the cloud's bbox centre)")
      ->expected(3)->delimiter(',')->check(Finite());
  std::vector<double> view;
  app.add_option("--view", view, "shorthand: from x,y,z, at x,y,z[, fov]")
      ->expected(6, 7)->delimiter(',')->check(Finite());
  app.add_option("--up", up, "up vector x,y,z")->expected(3)->delimiter(',')->check(Finite());
  app.add_option("--fov", fov, "field of view in degrees (of the shorter side)")->capture_default_str()->check(InRange(0.1, 179));
  double exposure = 0;
  CLI::Option* exposureOption =
      app.add_option("--exposure", exposure,
                     "for colour channels: scale by 2^EXPOSURE before display (stops; default: 0, or "
                     "for HDR values what puts their 99th percentile at white)")
          ->check(Finite());
  app.add_flag("--cull-backfacing", cullBackfacing,
               "skip disks facing away from the camera (closed surfaces: their far side never shows through)");
  app.add_option("--range", range, "value range lo,hi for scalars (default: per image min..max)")
      ->expected(2)->delimiter(',')->check(Finite());
  return tool.Run(argc, argv, [&] {
    if (!view.empty()) {
      if (view.size() < 6) throw UsageError("--view: expected fx,fy,fz,ax,ay,az[,fov]");
      from.assign(view.begin(), view.begin() + 3);
      at.assign(view.begin() + 3, view.begin() + 6);
      if (view.size() == 7) fov = view[6];
      if (!(fov >= 0.1 && fov <= 179)) throw UsageError("--view: fov must be between 0.1 and 179 degrees");
    }
    if (range.size() == 2 && !(range[0] < range[1]))
      throw UsageError("--range " + FormatNumber(range[0]) + "," + FormatNumber(range[1]) + ": expected lo,hi with lo < hi");
    PtcReader reader = Require(PtcReader::Open(file));
    const PtcHeader& h = reader.header();

    // Which floats to keep per pixel, and how to show them.
    std::vector<int> offsets;  // float offsets into the point's data
    std::vector<std::string> tiles;
    Show show = Show::Scalar;
    if (channel.empty()) {
      for (const PtcVariable& v : h.variables)
        if (v.type != PtcType::Matrix) {
          channel = v.name;
          break;
        }
      if (channel.empty()) throw ToolError(file + ": the cloud has no channel to show");
    }
    if (channel == "coeffs" || channel == "coeff_*") {
      const std::regex coeff("coeff_[0-9][0-9]");
      for (const PtcVariable& v : h.variables)
        if (v.type == PtcType::Float && std::regex_match(v.name, coeff)) {
          offsets.push_back(v.offset);
          tiles.push_back(v.name);
        }
      if (offsets.empty()) throw ToolError(file + ": no coeff_NN float channels");
    } else {
      const PtcVariable* v = h.FindVariable(channel);
      if (!v) {
        std::string names;
        for (const PtcVariable& u : h.variables) names += (names.empty() ? "" : ", ") + u.name;
        throw UsageError(file + ": no channel '" + channel + "' (channels: " + (names.empty() ? "none" : names) + ")");
      }
      if (v->type == PtcType::Matrix) throw UsageError(file + ": channel '" + channel + "' is a matrix; cannot show it");
      for (int k = 0; k < v->size(); ++k) offsets.push_back(v->offset + k);
      tiles.push_back(v->name);
      show = v->type == PtcType::Float    ? Show::Scalar
             : v->type == PtcType::Color  ? Show::Colour
             : v->type == PtcType::Point  ? Show::Point
                                          : Show::Direction;
    }

    // The camera.
    int w = 0, hgt = 0;
    if (!size.empty()) {
      char x;
      if (std::sscanf(size.c_str(), "%d%c%d", &w, &x, &hgt) != 3 || (x != 'x' && x != 'X') || w <= 0 || hgt <= 0 ||
          w > kMaxSide || hgt > kMaxSide)
        throw CLI::ValidationError("--resolution", "expected WxH (1.." + std::to_string(kMaxSide) + " each), got '" + size + "'");
    }
    const bool headerCamera = h.format[0] > 0 && h.format[1] > 0 && h.world2ndc != PtcHeader::Identity();
    PtcCamera cam;
    if (from.empty() && headerCamera) {
      cam = Require(PtcCamera::FromHeader(h, w, hgt));
      if (cam.width > kMaxSide || cam.height > kMaxSide) throw ToolError(file + ": format is too large; use --size");
    } else {
      const DVec3 lo(h.bbox[0], h.bbox[1], h.bbox[2]), hi(h.bbox[3], h.bbox[4], h.bbox[5]);
      const DVec3 centre = 0.5 * (lo + hi);
      const double extent = std::max(glm::length(hi - lo), 1e-6);
      const DVec3 target = at.empty() ? centre : DVec3(at[0], at[1], at[2]);
      const DVec3 eye = from.empty() ? centre - DVec3(0, 0, 1.5 * extent / std::tan(glm::radians(fov) / 2))
                                     : DVec3(from[0], from[1], from[2]);
      if (glm::length(target - eye) <= 0) throw UsageError("--look-from and --look-at are the same point");
      cam = PtcCamera::LookAt(eye, target, DVec3(up[0], up[1], up[2]), fov, w ? w : 512, hgt ? hgt : 512);
    }

    // Compose: one tile per shown channel (a grid for coefficients).
    const int count = int(tiles.size());
    const int cols = show == Show::Scalar ? int(std::ceil(std::sqrt(double(count)))) : 1;
    const int rows = (count + cols - 1) / cols;
    if (int64_t(cam.width) * cam.height * cols * rows > kMaxPixels)
      throw CLI::ValidationError("--resolution", std::to_string(cam.width) + "x" + std::to_string(cam.height) + " in a " +
                                               std::to_string(cols) + " x " + std::to_string(rows) +
                                               " grid is more than " + std::to_string(kMaxPixels >> 20) +
                                               " Mpixels; give a smaller --size");
    Frame frame(cam, int(offsets.size()));
    frame.cullBackfacing = cullBackfacing;
    std::vector<float> data(size_t(h.datasize)), picked(offsets.size());
    ProgressBar bar("ptcview", h.numPoints, tool.quiet() ? ProgressBar::Mode::Never : ProgressBar::Mode::Auto);
    for (;;) {
      Vec3 p, n;
      float r;
      if (!Require(reader.ReadPoint(&p.x, &n.x, &r, data.data()))) break;
      for (size_t k = 0; k < offsets.size(); ++k) picked[k] = data[size_t(offsets[k])];
      frame.Splat(cam, p, n, r, picked.data());
      bar.Update();
    }
    bar.Done();

    Image img(cam.width * cols, cam.height * rows, 4, 0.f);
    if (show == Show::Colour && !exposureOption->count()) exposure = AutoExposure(frame);
    float shownLo = std::numeric_limits<float>::infinity(), shownHi = -shownLo;  // over every tile
    for (int t = 0; t < count; ++t) {
      const int tx = (t % cols) * cam.width, ty = (t / cols) * cam.height;
      float lo[3], hi[3];
      for (int k = 0; k < (show == Show::Scalar ? 1 : 3); ++k) {
        const int comp = show == Show::Scalar ? t : k;
        if (range.size() == 2) lo[k] = float(range[0]), hi[k] = float(range[1]);
        else Range(frame, comp, lo[k], hi[k]);
        shownLo = std::min(shownLo, lo[k]), shownHi = std::max(shownHi, hi[k]);
      }
      for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
          const size_t i = size_t(y) * cam.width + x;
          if (!std::isfinite(frame.depth[i])) continue;
          const float* v = &frame.values[i * frame.floats];
          Vec3 c;
          switch (show) {
            case Show::Scalar: {
              const float span = hi[0] > lo[0] ? hi[0] - lo[0] : 1;
              c = Colormap(std::clamp((v[t] - lo[0]) / span, 0.f, 1.f));
              break;
            }
            case Show::Colour: c = float(std::exp2(exposure)) * Vec3(v[0], v[1], v[2]); break;
            case Show::Direction: c = 0.5f + 0.5f * Vec3(v[0], v[1], v[2]); break;
            case Show::Point:
              for (int k = 0; k < 3; ++k) c[k] = hi[k] > lo[k] ? (v[k] - lo[k]) / (hi[k] - lo[k]) : 0.5f;
              break;
          }
          float* px = img.At(tx + x, ty + y);
          px[0] = c.x, px[1] = c.y, px[2] = c.z, px[3] = 1;
        }
    }
    WriteOptions wo;
    wo.srgbEncode = show == Show::Colour;  // colormaps and directions are display values already
    Require(WriteImage(output, img, wo));
    // What the picture means: the colour map's range, or the exposure used.
    char how[160] = "";
    if (show == Show::Scalar)
      std::snprintf(how, sizeof how, ", colormap range %g .. %g%s", shownLo, shownHi,
                    count > 1 && range.empty() ? " (each tile its own min..max)" : "");
    else if (show == Show::Point)
      std::snprintf(how, sizeof how, ", each axis mapped over its range (%g .. %g)", shownLo, shownHi);
    else if (show == Show::Colour)
      std::snprintf(how, sizeof how, ", exposure %.3g%s", exposure,
                    exposureOption->count() ? "" : " (default: 99th percentile at white for HDR values)");
    const std::string grid =
        count > 1 ? " (" + std::to_string(cols) + " x " + std::to_string(rows) + " grid)" : std::string();
    tool.Summary("ptcview: %s: %d x %d%s, channel %s%s\n", output.c_str(), img.width, img.height, grid.c_str(),
                 channel.c_str(), how);
    return 0;
  });
}
