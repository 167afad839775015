// shfarm bake: shbake sharded by points as one array, merged by ptcmerge.
#pragma once

#include <string>

#include "tools/shfarm/farmfolder.h"

namespace shl::farm {

// Fills job (dir defaulting to OUTPUT.farm) with one task per shard and the
// ptcmerge of the shards into output. extraArgs: shbake options, quoted.
void PlanBake(FarmJob& job, const std::string& input, const std::string& output, int shards,
              const std::string& toolDir, const std::string& extraArgs);

}  // namespace shl::farm
