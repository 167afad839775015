#include "tools/shfarm/farmbake.h"

#include <algorithm>
#include <cstdio>

#include "ptc/ptcfile.h"
#include "tools/common/toolmain.h"
#include "tools/shfarm/farmshell.h"

namespace shl::farm {

void PlanBake(FarmJob& job, const std::string& in, const std::string& out, int shards, const std::string& toolDir,
              const std::string& extraArgs) {
  const std::string input = Absolute(in), output = Absolute(out);
  if (job.dir.empty()) job.dir = output + ".farm";
  job.dir = Absolute(job.dir);
  auto reader = Require(PtcReader::Open(input));
  const uint64_t points = reader.header().numPoints;
  if (points == 0) throw ToolError(input + ": no points");
  // Every point costs its rays (the same count for all), so equal shards
  // of points are equal in cost; shbake's shards are whole bake batches.
  shards = int(std::min<uint64_t>(uint64_t(shards), points));
  Stage stage;
  std::string parts;
  for (int i = 0; i < shards; ++i) {
    const std::string shard = job.dir + "/shards/" + std::to_string(i) + ".ptc";
    stage.tasks.push_back("mkdir -p " + Quote(job.dir + "/shards") + " && exec " + Quote(ToolPath(toolDir, "shbake")) +
                          " -q" + ThreadsArg(job.sbatch) + " --shard " + std::to_string(i) + "/" +
                          std::to_string(shards) + extraArgs + " " + Quote(input) + " " + Quote(shard));
    parts += " " + Quote(shard);
  }
  job.stages = {stage};
  job.mergeCommand = Quote(ToolPath(toolDir, "ptcmerge")) + " -q" + parts + " -o " + Quote(output);
  std::printf("shfarm: %llu points in %d shards\n", (unsigned long long)points, shards);
}

}  // namespace shl::farm
