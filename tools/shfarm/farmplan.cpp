#include "tools/shfarm/farmplan.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <queue>

#include "util/imageio.h"

namespace shl::farm {

std::vector<int> BalancedRows(const std::vector<double>& rowCost, int tiles) {
  const int rows = int(rowCost.size());
  tiles = std::clamp(tiles, 1, std::max(rows, 1));
  double total = 0;
  for (double c : rowCost) total += c;
  std::vector<int> bounds{0};
  if (rows == 0) return {0, 0};
  if (!(total > 0)) {
    for (int k = 1; k <= tiles; ++k) bounds.push_back(int(int64_t(rows) * k / tiles));
    return bounds;
  }
  double running = 0;
  int y = 0;
  for (int k = 1; k < tiles; ++k) {
    const double target = total * k / tiles;
    // Leave at least one row for each strip still to come.
    const int last = rows - (tiles - k);
    while (y < last && (y < bounds.back() + 1 || running + rowCost[size_t(y)] * 0.5 < target))
      running += rowCost[size_t(y++)];
    bounds.push_back(y);
  }
  bounds.push_back(rows);
  return bounds;
}

Expected<std::vector<double>> RowCostFromStrips(const std::vector<int>& bounds, const std::vector<double>& seconds) {
  if (bounds.size() < 2 || seconds.size() + 1 != bounds.size())
    return MakeError("strip costs: " + std::to_string(seconds.size()) + " timings for " +
                     std::to_string(bounds.size() - 1) + " strips");
  std::vector<double> rows(size_t(std::max(bounds.back(), 0)), 0.0);
  for (size_t k = 0; k < seconds.size(); ++k) {
    const int h = bounds[k + 1] - bounds[k];
    if (h <= 0 || bounds[k] < 0) return MakeError("strip costs: strip " + std::to_string(k) + " is empty");
    if (!std::isfinite(seconds[k]) || seconds[k] < 0)
      return MakeError("strip costs: strip " + std::to_string(k) + " has no valid time");
    for (int y = bounds[k]; y < bounds[k + 1]; ++y) rows[size_t(y)] = seconds[k] / h;
  }
  return rows;
}

double Makespan(const std::vector<double>& taskCost, int slots, double perTaskOverhead) {
  if (taskCost.empty()) return 0;
  slots = std::max(slots, 1);
  // Free times of the slots, earliest first.
  std::priority_queue<double, std::vector<double>, std::greater<>> free;
  for (int s = 0; s < slots; ++s) free.push(0.0);
  double end = 0;
  for (double c : taskCost) {
    const double start = free.top();
    free.pop();
    const double finish = start + perTaskOverhead + c;
    end = std::max(end, finish);
    free.push(finish);
  }
  return end;
}

std::vector<double> StripCosts(const std::vector<double>& rowCost, const std::vector<int>& bounds) {
  std::vector<double> out;
  for (size_t k = 0; k + 1 < bounds.size(); ++k) {
    double c = 0;
    for (int y = bounds[k]; y < bounds[k + 1] && y < int(rowCost.size()); ++y) c += rowCost[size_t(y)];
    out.push_back(c);
  }
  return out;
}

Status MergeStrips(const std::vector<std::string>& tileFiles, const std::vector<int>& bounds,
                   const std::string& output) {
  if (tileFiles.empty() || tileFiles.size() + 1 != bounds.size())
    return MakeError(output + ": " + std::to_string(tileFiles.size()) + " strips for " +
                     std::to_string(bounds.size() - 1) + " planned");
  auto first = ReadImageInfo(tileFiles[0]);
  if (!first) return MakeError(first.message());
  const ImageInfo& info = *first;
  Image whole;
  for (size_t k = 0; k < tileFiles.size(); ++k) {
    auto tileInfo = ReadImageInfo(tileFiles[k]);
    if (!tileInfo) return MakeError(tileInfo.message());
    if (tileInfo->channelNames != info.channelNames || tileInfo->bitsPerSample != info.bitsPerSample ||
        tileInfo->floatingPoint != info.floatingPoint || tileInfo->channels != info.channels)
      return MakeError(tileFiles[k] + ": channels or sample type differ from those of " + tileFiles[0]);
    auto tile = ReadImage(tileFiles[k]);
    if (!tile) return MakeError(tile.message());
    const int rows = bounds[k + 1] - bounds[k];
    if (tile->height != rows || tile->width != info.width || tile->channels != info.channels)
      return MakeError(tileFiles[k] + ": " + std::to_string(tile->width) + "x" + std::to_string(tile->height) +
                       " pixels, but its strip is " + std::to_string(info.width) + "x" + std::to_string(rows));
    if (k == 0) whole = Image(info.width, bounds.back(), info.channels);
    std::memcpy(whole.At(0, bounds[k]), tile->pixels.data(), tile->pixels.size() * sizeof(float));
  }
  WriteOptions wo;
  wo.srgbEncode = false;  // the values are stored ones, as the renderer's display wrote them
  wo.integerBits = info.floatingPoint ? 0 : info.bitsPerSample;
  wo.channelNames = info.channelNames;
  return WriteImage(output, whole, wo);
}

}  // namespace shl::farm
