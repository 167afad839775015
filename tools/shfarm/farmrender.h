// shfarm render: shrender cut into row strips by --crop (per frame of a
// sequence), the strips stacked back into every display and AOV; and the
// replay of measured strip costs (simulate).
#pragma once

#include <string>
#include <vector>

#include "tools/shfarm/farmfolder.h"

namespace shl::farm {

struct RenderRequest {
  std::string rib;
  std::string res;        // WxH
  int tiles = 4;
  std::string costsFrom;  // farm folder of an earlier render of the frame
  std::string frames;     // "A-B" or ""
};

// Fills job (dir defaulting to SCENE.farm in the working folder) with one
// task per frame and strip, and the merge into the working folder.
// extraArgs: shrender options, quoted.
void PlanRender(FarmJob& job, const RenderRequest& r, const std::string& toolDir, const std::string& extraArgs);

// The merge job of a render: stacks the strips of every file into workDir.
int MergeTiles(const std::string& dir, const std::string& workDir);

// Prints the predicted makespans of a finished render's measured row costs.
int Simulate(const std::string& dir, const std::vector<int>& nodes, int tiles, double overhead);

}  // namespace shl::farm
