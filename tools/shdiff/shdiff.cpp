// shdiff A B [-o diff.png]: how far image A is from image B (the reference),
// in the manner of OpenImageIO's idiff: mean, RMS and peak error, PSNR, the
// largest difference and where, plus the relative RMS error the examples'
// quality figures quote: sqrt(sum (a-b)^2 / sum b^2) over the compared
// pixels and the first three channels. Pixels are compared where both
// images cover something (alpha > 0 in both, when they have alpha;
// --all compares every pixel). -o writes |a - b| times --scale.
// Exit code 0, or 1 when --fail is given and the relative RMS error is above
// it (and for unreadable or mismatched images).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "tools/common/toolmain.h"
#include "util/imageio.h"

using namespace shl;

int main(int argc, char** argv) {
  Tool tool("shdiff", "Compare two renders: RMSE, relative RMSE, PSNR, peak error and a difference image");
  std::string a, b, output;
  double scale = 1, fail = -1;
  bool all = false;
  auto& app = tool.app();
  app.add_option("image", a, "the image to judge (EXR, TIFF, HDR, PNG, ...)")->required();
  app.add_option("reference", b, "the reference image")->required();
  app.add_option("-o,--output", output, "difference image |a - b| * scale");
  app.add_option("--scale", scale, "multiplier of the difference image")->capture_default_str()->check(Positive());
  app.add_flag("--all", all, "compare every pixel, covered or not");
  app.add_option("--fail", fail, "exit 1 when the relative RMS error is above this (e.g. 0.05)")->check(NonNegative());
  return tool.Run(argc, argv, [&] {
    const Image ia = Require(ReadImage(a)), ib = Require(ReadImage(b));
    if (ia.width != ib.width || ia.height != ib.height)
      throw ToolError(a + " is " + std::to_string(ia.width) + "x" + std::to_string(ia.height) + ", " + b + " is " +
                      std::to_string(ib.width) + "x" + std::to_string(ib.height));
    const int ca = std::min(ia.channels, 3), cb = std::min(ib.channels, 3);
    const int colour = std::max(ca, cb);
    auto value = [](const Image& im, int x, int y, int k) {
      const float* p = im.At(x, y);
      return double(p[std::min(k, std::min(im.channels, 3) - 1)]);  // grey images repeat their one channel
    };
    auto covered = [&](const Image& im, int x, int y) { return im.channels < 4 || im.At(x, y)[3] > 0; };
    Image diff(ia.width, ia.height, 3, 0.f);
    double sum = 0, sumSq = 0, refSq = 0, peak = 0, maxRef = 0, meanA = 0, meanB = 0;
    int64_t pixels = 0;
    int px = 0, py = 0, pk = 0;
    for (int y = 0; y < ia.height; ++y)
      for (int x = 0; x < ia.width; ++x) {
        if (!all && !(covered(ia, x, y) && covered(ib, x, y))) continue;
        ++pixels;
        for (int k = 0; k < colour; ++k) {
          const double va = value(ia, x, y, k), vb = value(ib, x, y, k), d = va - vb;
          if (!std::isfinite(d)) throw ToolError("pixel " + std::to_string(x) + "," + std::to_string(y) + " is not finite");
          sum += std::abs(d), sumSq += d * d, refSq += vb * vb, meanA += va, meanB += vb;
          maxRef = std::max(maxRef, std::abs(vb));
          if (std::abs(d) > peak) peak = std::abs(d), px = x, py = y, pk = k;
          diff.At(x, y)[k] = float(std::abs(d) * scale);
        }
        if (colour == 1) diff.At(x, y)[1] = diff.At(x, y)[2] = diff.At(x, y)[0];
      }
    if (pixels == 0) throw ToolError("no pixel is covered in both images (use --all to compare every pixel)");
    const double n = double(pixels) * colour;
    const double rmse = std::sqrt(sumSq / n);
    const double relative = refSq > 0 ? std::sqrt(sumSq / refSq) : (sumSq > 0 ? INFINITY : 0);
    const double psnr = rmse > 0 ? 20 * std::log10((maxRef > 0 ? maxRef : 1) / rmse) : INFINITY;
    if (!output.empty()) {
      WriteOptions wo;
      wo.srgbEncode = false;  // a data image: the difference as is
      Require(WriteImage(output, diff, wo));
    }
    const char* channel = "RGB";
    std::printf("shdiff: %s vs %s: %d x %d, %lld pixels compared%s\n", a.c_str(), b.c_str(), ia.width, ia.height,
                (long long)pixels, all ? "" : " (covered in both)");
    std::printf("  Mean value = %.6g vs %.6g (a bias shows here)\n", meanA / n, meanB / n);
    std::printf("  Mean error = %.6g\n  RMS error = %.6g\n  Relative RMS error = %.2f%%\n  Peak SNR = %.4g\n",
                sum / n, rmse, 100 * relative, psnr);
    std::printf("  Max error  = %.6g @ (%d, %d, %c)  values are %.6g vs %.6g\n", peak, px, py,
                colour == 1 ? 'Y' : channel[pk], value(ia, px, py, pk), value(ib, px, py, pk));
    if (!output.empty()) std::printf("  difference image: %s (|a - b| x %g)\n", output.c_str(), scale);
    if (fail >= 0 && relative > fail) {
      std::printf("FAILURE: relative RMS error %.2f%% is above %.2f%%\n", 100 * relative, 100 * fail);
      return 1;
    }
    return 0;
  });
}
