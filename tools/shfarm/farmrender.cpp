#include "tools/shfarm/farmrender.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tools/common/toolmain.h"
#include "tools/shfarm/farmplan.h"
#include "tools/shfarm/farmshell.h"

namespace shl::farm {
namespace {

namespace fs = std::filesystem;

std::vector<int> ReadBounds(const std::string& dir) {
  std::ifstream in(dir + "/plan");
  std::string k;
  std::vector<int> bounds;
  while (in >> k) {
    if (k == "bounds") {
      int y;
      std::string line;
      std::getline(in, line);
      std::istringstream f(line);
      while (f >> y) bounds.push_back(y);
    }
  }
  return bounds;
}

std::vector<double> TaskSeconds(const std::string& dir, int n) {
  std::vector<double> s;
  for (int i = 0; i < n; ++i) {
    auto f = DoneFields(dir + "/tasks/" + std::to_string(i) + ".done");
    if (!f.count("seconds")) throw ToolError(dir + ": task " + std::to_string(i) + " has no measured time (not done)");
    s.push_back(std::atof(f["seconds"].c_str()));
  }
  return s;
}

// Per-row costs measured by an earlier tiled render of the same frame.
std::vector<double> MeasuredRowCost(const std::string& dir, int rows) {
  const std::vector<int> bounds = ReadBounds(dir);
  if (bounds.size() < 2) throw ToolError(dir + ": not a shfarm render folder (no strip bounds in plan)");
  if (bounds.back() != rows)
    throw ToolError(dir + ": measured on " + std::to_string(bounds.back()) + " rows, this frame has " +
                    std::to_string(rows));
  // Task f * strips + k is strip k of frame f: a strip's cost is its frames' sum.
  const size_t strips = bounds.size() - 1;
  const std::vector<double> tasks = TaskSeconds(dir, TaskCount(dir));
  std::vector<double> seconds(strips, 0.0);
  for (size_t i = 0; i < tasks.size(); ++i) seconds[i % strips] += tasks[i];
  return Require(RowCostFromStrips(bounds, seconds));
}

}  // namespace

void PlanRender(FarmJob& job, const RenderRequest& r, const std::string& toolDir, const std::string& extraArgs) {
  const std::string rib = Absolute(r.rib);
  if (job.dir.empty()) job.dir = (fs::path(job.workDir) / fs::path(rib).stem()).string() + ".farm";
  job.dir = Absolute(job.dir);
  int w = 0, h = 0;
  char x = 0;
  std::istringstream res(r.res);
  if (!(res >> w >> x >> h) || (x != 'x' && x != 'X') || w <= 0 || h <= 0 || w > 65536 || h > 65536)
    throw UsageError("--res: expected WxH, got '" + r.res + "'");
  std::vector<double> rowCost(size_t(h), 1.0);  // uniform until measured
  if (!r.costsFrom.empty()) rowCost = MeasuredRowCost(Absolute(r.costsFrom), h);
  const std::vector<int> bounds = BalancedRows(rowCost, r.tiles);
  const int tiles = int(bounds.size()) - 1;
  job.plan = "bounds";
  for (int y : bounds) job.plan += " " + std::to_string(y);
  job.plan += "\n";
  // Frames of a sequence: one task per frame and strip (task f * tiles + k);
  // without --frames every task renders all frames of its strip.
  std::vector<std::string> frameArgs{""};
  if (!r.frames.empty()) {
    int a = 0, b = 0;
    char dash = 0, extraChar = 0;
    std::istringstream f(r.frames);
    if (!(f >> a >> dash >> b) || dash != '-' || (f >> extraChar) || a > b || b - a >= 100000)
      throw UsageError("--frames: expected A-B (A <= B), got '" + r.frames + "'");
    frameArgs.clear();
    for (int n = a; n <= b; ++n) frameArgs.push_back(" --frames " + std::to_string(n));
  }
  Stage stage;
  for (const std::string& frameArg : frameArgs)
    for (int k = 0; k < tiles; ++k) {
      char crop[96];
      // Row y0 starts at fraction y0/h: shrender's ceil(h * f) gives back y0.
      std::snprintf(crop, sizeof crop, " --crop 0 1 %.9g %.9g", double(bounds[k]) / h, double(bounds[k + 1]) / h);
      // Strip k of every frame writes into tiles/k (each frame its own
      // files, each file written whole or not at all, so a retry just
      // writes it again).
      const std::string tileDir = job.dir + "/tiles/" + std::to_string(k);
      stage.tasks.push_back("mkdir -p " + Quote(tileDir) + " && exec " + Quote(ToolPath(toolDir, "shrender")) + " -q" +
                            ThreadsArg(job.sbatch) + " --res " + r.res + crop + frameArg +
                            " --exr-float --output-dir " + Quote(tileDir) + extraArgs + " " + Quote(rib));
    }
  job.stages = {stage};
  job.mergeCommand = Quote(ToolPath(toolDir, "shfarm")) + " -q merge-tiles " + Quote(job.dir) + " --into " + Quote(job.workDir);
  std::printf("shfarm: %zu frame task(s) of %dx%d pixels in %d strips (rows", frameArgs.size(), w, h, tiles);
  for (int y : bounds) std::printf(" %d", y);
  std::printf(")\n");
}

int MergeTiles(const std::string& dir, const std::string& workDir) {
  const std::vector<int> bounds = ReadBounds(dir);
  if (bounds.size() < 2) throw ToolError(dir + ": no strip bounds in plan");
  const int tiles = int(bounds.size()) - 1;
  const fs::path first = fs::path(dir) / "tiles" / "0";
  std::vector<fs::path> files;
  for (auto& e : fs::recursive_directory_iterator(first))
    if (e.is_regular_file()) files.push_back(fs::relative(e.path(), first));
  if (files.empty()) throw ToolError(first.string() + ": the render wrote no file");
  for (const fs::path& rel : files) {
    std::vector<std::string> parts;
    for (int k = 0; k < tiles; ++k) parts.push_back((fs::path(dir) / "tiles" / std::to_string(k) / rel).string());
    const fs::path out = fs::path(workDir) / rel;
    fs::create_directories(out.parent_path());
    Require(MergeStrips(parts, bounds, out.string()));
    std::printf("shfarm: wrote %s\n", out.string().c_str());
  }
  return 0;
}

int Simulate(const std::string& dir, const std::vector<int>& nodes, int tiles, double overhead) {
  const std::vector<int> bounds = ReadBounds(dir);
  if (bounds.size() < 2) throw ToolError(dir + ": not a shfarm render folder (no strip bounds in plan)");
  const int rows = bounds.back();
  const std::vector<double> rowCost = MeasuredRowCost(dir, rows);
  double total = 0;
  for (double c : rowCost) total += c;
  if (tiles <= 0) tiles = int(bounds.size()) - 1;
  std::vector<int> equal;
  for (int k = 0; k <= tiles; ++k) equal.push_back(int(int64_t(rows) * k / tiles));
  const auto balanced = BalancedRows(rowCost, tiles);
  // The thesis' split: 6 bands of rows, each cut into 8 tiles of equal area
  // (the measurement resolves rows, so a band's cost is shared evenly).
  std::vector<int> bands;
  for (int k = 0; k <= 6; ++k) bands.push_back(int(int64_t(rows) * k / 6));
  std::vector<double> thesis;
  for (double c : StripCosts(rowCost, bands))
    for (int j = 0; j < 8; ++j) thesis.push_back(c / 8);
  std::printf("shfarm: %d rows, measured %.3f s of task time in %zu strips; per-task overhead %.2f s\n", rows, total,
              bounds.size() - 1, overhead);
  std::printf("%8s %14s %14s %14s %14s\n", "slots", "ideal", "equal strips", "balanced", "8x6 tiles");
  for (int n : nodes) {
    std::printf("%8d %13.3fs %13.3fs %13.3fs %13.3fs\n", n, total / n + overhead,
                Makespan(StripCosts(rowCost, equal), n, overhead), Makespan(StripCosts(rowCost, balanced), n, overhead),
                Makespan(thesis, n, overhead));
  }
  return 0;
}

}  // namespace shl::farm
