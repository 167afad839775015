#include "shadeops/sh/envmap.h"

#include <cmath>
#include <string>

#include "util/parallel.h"

namespace shl {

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
  // Each row accumulates in double into its own slot, then rows are summed
  // in order: the result does not depend on the thread count.
  std::vector<double> rows(size_t(h) * n * 3, 0.0);
  std::vector<int> badRow(size_t(h), -1);
  ParallelFor(0, h, 4, [&](int64_t begin, int64_t end) {
    std::vector<double> y(static_cast<size_t>(n));
    for (int64_t r = begin; r < end; ++r) {
      const double dOmega = LatLongTexelSolidAngle(int(r), w, h);
      double* acc = &rows[size_t(r) * n * 3];
      for (int x = 0; x < w; ++x) {
        const float* p = map.At(x, int(r));
        const double red = p[0];
        const double green = map.channels >= 3 ? p[1] : p[0];
        const double blue = map.channels >= 3 ? p[2] : p[0];
        if (!std::isfinite(red) || !std::isfinite(green) || !std::isfinite(blue)) {
          badRow[r] = x;
          return;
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
  });
  for (int r = 0; r < h; ++r)
    if (badRow[r] >= 0)
      return MakeError(name + ": pixel (" + std::to_string(badRow[r]) + ", " + std::to_string(r) +
                       ") is not finite");
  std::vector<double> sum(size_t(n) * 3, 0.0);
  for (int r = 0; r < h; ++r)
    for (int i = 0; i < n * 3; ++i) sum[i] += rows[size_t(r) * n * 3 + i];
  ShApplyWindow(window, bands, sum.data(), 3);
  ShRgb out;
  out.bands = bands;
  out.coefficients.resize(size_t(n));
  for (int i = 0; i < n; ++i)
    out.coefficients[i] = Vec3(float(sum[i * 3]), float(sum[i * 3 + 1]), float(sum[i * 3 + 2]));
  return out;
}

Expected<ShRgb> ProjectLatLongFile(const std::string& path, int bands, ShWindow window,
                                   LatLongLayout layout) {
  auto image = ReadImage(path);
  if (!image) return image.status();
  return ProjectLatLong(*image, bands, window, path, layout);
}

Expected<Image> RenderLatLong(const ShRgb& sh, int width, LatLongLayout layout) {
  if (Status s = ShCheckBands(sh.bands); !s) return s;
  if (sh.coefficients.size() != size_t(ShCoefficientCount(sh.bands)))
    return MakeError("SH lat-long render: " + std::to_string(sh.coefficients.size()) +
                     " coefficients for " + std::to_string(sh.bands) + " bands");
  if (width < 2 || width % 2 != 0 || width > 65536)
    return MakeError("SH lat-long render: width " + std::to_string(width) +
                     " must be even and in 2..65536");
  const int h = width / 2, n = ShCoefficientCount(sh.bands);
  Image img(width, h, 3);
  ParallelFor(0, h, 4, [&](int64_t begin, int64_t end) {
    std::vector<double> y(static_cast<size_t>(n));
    for (int64_t r = begin; r < end; ++r)
      for (int x = 0; x < width; ++x) {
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
      }
  });
  return img;
}

}  // namespace shl
