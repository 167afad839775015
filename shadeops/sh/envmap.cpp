#include "shadeops/sh/envmap.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "shadeops/sh/irradiance.h"
#include "util/parallel.h"

namespace shl {

namespace {

std::string ShortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Rounds interleaved RGB coefficients to float; one beyond the float range
// is an error (prefix + which coefficient) rather than an inf in a file.
Expected<ShRgb> ToFloatCoefficients(int bands, const double* rgb, const std::string& prefix) {
  ShRgb out;
  out.bands = bands;
  out.coefficients.resize(size_t(ShCoefficientCount(bands)));
  for (size_t i = 0; i < out.coefficients.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const double v = rgb[i * 3 + k];
      out.coefficients[i][k] = float(v);
      if (!std::isfinite(out.coefficients[i][k]))
        return MakeError(prefix + "SH coefficient " + std::to_string(i) + " (" + "rgb"[k] + ") is " +
                         ShortNumber(v) + ", beyond the float range");
    }
  return out;
}

}  // namespace

Expected<LatLongLayout> ParseLatLongLayout(const std::string& name) {
  if (name == "thesis") return LatLongLayout::Thesis;
  if (name == "blender") return LatLongLayout::Blender;
  return MakeError("unknown lat-long layout '" + name + "' (use thesis or blender)");
}

DVec3 LatLongDirection(double x, double y, int width, int height, LatLongLayout layout) {
  const double u = x / width;
  const double phi = layout == LatLongLayout::Thesis ? 2 * kPi * u : kPi - 2 * kPi * u;
  const double theta = kPi * y / height;
  return DirectionFromSpherical(theta, phi);
}

double LatLongTexelSolidAngle(int y, int width, int height) {
  const double t0 = kPi * y / height, t1 = kPi * (y + 1) / height;
  return (2 * kPi / width) * (std::cos(t0) - std::cos(t1));
}

Expected<ShRgb> ProjectLatLong(const Image& map, int bands, ShWindow window,
                               const std::string& name, LatLongLayout layout) {
  if (Status s = ShCheckBands(bands); !s) return MakeError(name + ": " + s.message());
  if (map.width <= 0 || map.height <= 0 || map.channels <= 0 ||
      map.pixels.size() != size_t(map.width) * map.height * map.channels)
    return MakeError(name + ": empty or inconsistent image");
  if (map.width != 2 * map.height)
    return MakeError(name + ": " + std::to_string(map.width) + "x" + std::to_string(map.height) +
                     " is not a lat-long map (width must be twice the height)");
  const int w = map.width, h = map.height, n = ShCoefficientCount(bands);
  // Fixed blocks of rows accumulate in double into their own slot, then the
  // blocks are summed in order: the result does not depend on the thread
  // count, and memory is (rows / kRowsPerBlock) partial sums, not one per row.
  constexpr int kRowsPerBlock = 16;
  const int blocks = (h + kRowsPerBlock - 1) / kRowsPerBlock;
  std::vector<double> partial(size_t(blocks) * n * 3, 0.0);
  std::vector<int64_t> badPixel(size_t(blocks), -1);
  ParallelFor(0, blocks, 1, [&](int64_t begin, int64_t end) {
    std::vector<double> y(static_cast<size_t>(n));
    for (int64_t blk = begin; blk < end; ++blk) {
      double* acc = &partial[size_t(blk) * n * 3];
      const int r0 = int(blk) * kRowsPerBlock, r1 = std::min(h, r0 + kRowsPerBlock);
      for (int r = r0; r < r1 && badPixel[blk] < 0; ++r) {
        const double dOmega = LatLongTexelSolidAngle(r, w, h);
        for (int x = 0; x < w; ++x) {
          const float* p = map.At(x, r);
          const double red = p[0];
          const double green = map.channels >= 3 ? p[1] : p[0];
          const double blue = map.channels >= 3 ? p[2] : p[0];
          if (!std::isfinite(red) || !std::isfinite(green) || !std::isfinite(blue)) {
            badPixel[blk] = int64_t(r) * w + x;
            break;
          }
          if (red == 0 && green == 0 && blue == 0) continue;
          const DVec3 d = LatLongDirection(x + 0.5, r + 0.5, w, h, layout);
          if (bands <= kShMaxFastBands)
            ShEvalFast(bands, d, y.data());
          else
            ShEvalGeneric(bands, d, y.data());
          for (int i = 0; i < n; ++i) {
            const double yw = y[i] * dOmega;
            acc[i * 3 + 0] += red * yw;
            acc[i * 3 + 1] += green * yw;
            acc[i * 3 + 2] += blue * yw;
          }
        }
      }
    }
  });
  for (int blk = 0; blk < blocks; ++blk)
    if (badPixel[blk] >= 0)
      return MakeError(name + ": pixel (" + std::to_string(badPixel[blk] % w) + ", " +
                       std::to_string(badPixel[blk] / w) + ") is not finite");
  std::vector<double> sum(size_t(n) * 3, 0.0);
  for (int blk = 0; blk < blocks; ++blk)
    for (int i = 0; i < n * 3; ++i) sum[i] += partial[size_t(blk) * n * 3 + i];
  ShApplyWindow(window, bands, sum.data(), 3);
  return ToFloatCoefficients(bands, sum.data(), name + ": the map's values are too large: ");
}

Expected<ShRgb> ShIrradianceRgb(const ShRgb& lighting, const std::string& name) {
  std::vector<double> c(lighting.coefficients.size() * 3);
  for (size_t i = 0; i < lighting.coefficients.size(); ++i)
    for (int k = 0; k < 3; ++k) c[i * 3 + k] = lighting.coefficients[i][k];
  ShConvolveIrradiance(lighting.bands, c.data(), c.data(), 3);
  return ToFloatCoefficients(lighting.bands, c.data(), name + ": the irradiance is too large: ");
}

Expected<ShRgb> ProjectLatLongFile(const std::string& path, int bands, ShWindow window,
                                   LatLongLayout layout) {
  auto image = ReadImage(path);
  if (!image) return image.status();
  return ProjectLatLong(*image, bands, window, path, layout);
}

Expected<Image> RenderLatLong(const ShRgb& sh, int width, LatLongLayout layout,
                              const std::string& name) {
  if (Status s = ShCheckBands(sh.bands); !s) return s;
  if (sh.coefficients.size() != size_t(ShCoefficientCount(sh.bands)))
    return MakeError(name + ": " + std::to_string(sh.coefficients.size()) + " coefficients for " +
                     std::to_string(sh.bands) + " bands");
  if (width < 2 || width % 2 != 0 || width > 65536)
    return MakeError(name + ": width " + std::to_string(width) + " must be even and in 2..65536");
  const int h = width / 2, n = ShCoefficientCount(sh.bands);
  Image img(width, h, 3);
  // Per row, the first texel whose value does not fit a float (-1: none).
  std::vector<int> badColumn(size_t(h), -1);
  std::vector<double> badValue(size_t(h), 0.0);
  ParallelFor(0, h, 4, [&](int64_t begin, int64_t end) {
    std::vector<double> y(static_cast<size_t>(n));
    for (int64_t r = begin; r < end; ++r)
      for (int x = 0; x < width && badColumn[r] < 0; ++x) {
        const DVec3 d = LatLongDirection(x + 0.5, r + 0.5, width, h, layout);
        if (sh.bands <= kShMaxFastBands)
          ShEvalFast(sh.bands, d, y.data());
        else
          ShEvalGeneric(sh.bands, d, y.data());
        DVec3 c(0.0);
        for (int i = 0; i < n; ++i) c += DVec3(sh.coefficients[i]) * y[i];
        float* p = img.At(x, int(r));
        p[0] = float(c.x);
        p[1] = float(c.y);
        p[2] = float(c.z);
        if (!IsFinite(Vec3(p[0], p[1], p[2]))) {
          badColumn[r] = x;
          badValue[r] = std::max({std::abs(c.x), std::abs(c.y), std::abs(c.z)});
        }
      }
  });
  for (int r = 0; r < h; ++r)
    if (badColumn[r] >= 0)
      return MakeError(name + ": texel (" + std::to_string(badColumn[r]) + ", " + std::to_string(r) +
                       ") is " + ShortNumber(badValue[r]) + ", beyond the float range");
  return img;
}

}  // namespace shl
