// brickmake: build a brick map (.bkm) from one or more point clouds (.ptc),
// with the options of the thesis' MakeSH pass (appendix E.1):
//   brickmake -maxerror 0.004 -progress 2 -omitgeometry 1 in.ptc out.bkm
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "brickmap/brickmap.h"
#include "brickmap/ptcinput.h"
#include "tools/common/singledash.h"
#include "tools/common/toolmain.h"
#include "util/progress.h"

int main(int argc, char** argv) {
  using namespace shl;
  Tool tool("brickmake", "Build a brick map (.bkm) from point clouds (.ptc)");
  std::vector<std::string> files;
  BuildOptions options;
  int omitGeometry = 0, progress = 0;
  CLI::App& app = tool.app();
  app.add_option("files", files, "IN.ptc... OUT.bkm")->required()->expected(2, -1);
  app.add_option("--maxerror", options.maxError, "largest error a pruned brick may leave, relative to each channel's largest magnitude")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& text) {
            // CLI::NonNegativeNumber would print its range, 0 to 1.8e308 in full.
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            return !text.empty() && *end == '\0' && v >= 0 && std::isfinite(v)
                       ? std::string()
                       : "expected a non-negative number, got '" + text + "'";
          },
          "NONNEGATIVE"));
  app.add_option("--maxdepth", options.maxDepth, "deepest octree level (root = 0)")
      ->capture_default_str()->check(CLI::Range(0, kMaxDepth));
  app.add_option("--radiusscale", options.radiusScale, "scale point radii before choosing their level")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--omitgeometry", omitGeometry, "1: store no per-voxel normals (3D texture use only)")
      ->capture_default_str()->check(CLI::Range(0, 1));
  app.add_option("--progress", progress, "0: quiet, 1 or 2: progress bar")->capture_default_str();
  app.footer("Options also take one dash (-maxerror 0.004), as RenderMan's brickmake does.");
  SingleDashArgs args(argc, argv, {"maxerror", "maxdepth", "radiusscale"}, {"omitgeometry", "progress"});
  return tool.Run(args.argc(), args.argv(), [&] {
    const auto start = std::chrono::steady_clock::now();
    const std::string out = files.back();
    files.pop_back();
    if (std::filesystem::path(out).extension() != ".bkm")
      throw ToolError(out + ": the output should be a .bkm file (last argument)");
    options.omitGeometry = omitGeometry != 0;
    std::vector<PointSet> clouds;
    uint64_t points = 0;
    for (const std::string& f : files) {
      clouds.push_back(Require(LoadPointSet(f)));
      points += clouds.back().Size();
    }
    const auto mode = progress > 0 && !tool.quiet() ? ProgressBar::Mode::Always : ProgressBar::Mode::Never;
    auto bar = std::make_unique<ProgressBar>("brickmake", 1000, mode);
    uint64_t shown = 0;
    options.progress = [&](const char* stage, double f) {
      // Splatting is the first half of the bar, pruning the second.
      const double overall = std::string_view(stage) == "splat" ? 0.5 * f : 0.5 + 0.5 * f;
      const uint64_t now = std::min<uint64_t>(1000, uint64_t(overall * 1000));
      if (now > shown) {
        bar->Update(now - shown);
        shown = now;
      }
    };
    BrickMapData map = Require(BuildBrickMap(clouds, options));
    clouds.clear();
    Require(WriteBrickMap(out, map));
    bar->Done();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const BrickMapInfo& info = map.info;
    std::printf("%s: %llu points in %zu file(s), %d channel(s), %d level(s)\n", out.c_str(),
                (unsigned long long)points, files.size(), int(info.channels.size()), info.levels);
    std::printf("%5s %10s %12s %10s\n", "level", "bricks", "voxels", "voxel size");
    uint64_t bricks = 0, voxels = 0;
    for (int d = 0; d < info.levels; ++d) {
      std::printf("%5d %10llu %12llu %10.4g\n", d, (unsigned long long)info.bricksPerLevel[d],
                  (unsigned long long)info.voxelsPerLevel[d], info.VoxelSize(d));
      bricks += info.bricksPerLevel[d];
      voxels += info.voxelsPerLevel[d];
    }
    std::error_code noSize;  // a FIFO or device written through has none
    const auto size = std::filesystem::file_size(out, noSize);
    std::printf("total %llu bricks, %llu voxels; ", (unsigned long long)bricks, (unsigned long long)voxels);
    if (!noSize) std::printf("file size %llu bytes (%.2f MB); ", (unsigned long long)size, double(size) / 1048576.0);
    std::printf("%.2f s\n", seconds);
    return 0;
  });
}
