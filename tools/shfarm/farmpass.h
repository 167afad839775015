// shfarm pass: a shpass pipeline (docs/shpass.md) on the farm. Each pass is
// one job array whose elements are the frames; a pass' array runs after
// the arrays of the passes it reads (afterok), so the chain RenderSH ->
// BakeSHLighting -> MakeSH -> final is four arrays, and a task is
// `shpass run FILE --pass P --frames F --reuse <the passes P reads>`: shpass
// itself writes the RIB, runs the program and keeps the files atomically,
// exactly as on one machine, and skips what is up to date.
#pragma once

#include <string>
#include <vector>

#include "tools/shfarm/farmfolder.h"

namespace shl::farm {

struct PassRequest {
  std::string passFile;
  std::string frames;              // "A-B", "N" or "" (the scene's)
  std::vector<std::string> force;  // passes remade even when up to date
};

// Fills job (dir defaulting to FILE.farm in the working folder) with one
// stage per pass of the pass file (asked of `shpass passes`). extraArgs:
// more `shpass run` options, quoted.
void PlanPasses(FarmJob& job, const PassRequest& r, const std::string& toolDir, const std::string& extraArgs);

}  // namespace shl::farm
