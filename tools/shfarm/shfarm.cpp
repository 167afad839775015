// shfarm: runs shbake, shrender and shpass pipelines as Slurm job arrays
// whose merged results are bit-identical to a one-machine run (docs/farm.md).
//
//   shfarm bake IN.ptc OUT.ptc --shards N [options] [-- shbake options]
//   shfarm render SCENE.rib --res WxH --tiles N [options] [-- shrender options]
//   shfarm pass FILE.toml [--frames A-B] [options] [-- shpass run options]
//   shfarm status DIR | resume DIR | wait DIR | simulate DIR --nodes N
//
// The command line only; the farm folder and Slurm (farmfolder.h), what each
// kind of job runs (farmbake.h, farmrender.h, farmpass.h) and the planning
// arithmetic (farmplan.h) are modules of their own.
#include <string>
#include <vector>

#include "tools/common/toolmain.h"
#include "tools/shfarm/farmbake.h"
#include "tools/shfarm/farmfolder.h"
#include "tools/shfarm/farmpass.h"
#include "tools/shfarm/farmrender.h"
#include "tools/shfarm/farmshell.h"

int main(int argc, char** argv) {
  using namespace shl::farm;
  shl::Tool tool("shfarm",
                 "Run shbake, shrender and shpass pipelines as Slurm job arrays, merged bit-identically (docs/farm.md)");
  auto& app = tool.app();
  app.require_subcommand(1);

  FarmJob job;
  bool dryRun = false, wait = false;
  int resubmits = 2;
  double timeout = 0;
  std::string toolDir;
  std::vector<std::string> toolArgs;
  auto common = [&](CLI::App* c) {
    c->add_option("--dir", job.dir, "the farm folder, on storage every node sees (default OUTPUT.farm)");
    c->add_option("--retries", job.retries, "times a failing task is run again inside its array task")
        ->capture_default_str()
        ->check(CLI::Range(0, 100));
    c->add_option("--resubmits", resubmits,
                  "times `wait` submits the missing tasks again after Slurm ended some (scancel, lost node)")
        ->capture_default_str()
        ->check(CLI::Range(0, 100));
    c->add_flag("--dry-run", dryRun, "print the sbatch scripts and task commands, submit nothing");
    c->add_flag("--wait", wait, "wait until the merge finished (resubmitting missing tasks), then exit");
    c->add_option("--timeout", timeout, "with --wait: give up after this many seconds (0: never)")->check(shl::NonNegative());
    c->add_option("--tool-dir", toolDir,
                  "where shbake, shrender, ptcmerge, shpass and shfarm are (default: beside shfarm)");
    AddSbatchOptions(*c, job.sbatch);
  };

  std::string input, output;
  int shards = 4;
  auto* bake = app.add_subcommand("bake", "shbake IN OUT sharded by points, merged with ptcmerge");
  bake->add_option("input", input, "point cloud (.ptc)")->required();
  bake->add_option("output", output, "baked point cloud to write")->required();
  bake->add_option("--shards,-n", shards, "array tasks (equal points x rays each)")->capture_default_str()->check(CLI::Range(1, 100000));
  bake->add_option("args", toolArgs, "shbake options, after --");
  common(bake);

  RenderRequest renderRequest;
  auto* render = app.add_subcommand("render", "shrender SCENE tiled into row strips by --crop, merged into every display");
  render->add_option("scene", renderRequest.rib, "RIB file")->required();
  render->add_option("--res", renderRequest.res, "WxH pixels (passed to every tile)")->required();
  render->add_option("--tiles,-n", renderRequest.tiles, "array tasks (row strips)")->capture_default_str()->check(CLI::Range(1, 65536));
  render->add_option("--costs-from", renderRequest.costsFrom,
                     "farm folder of an earlier render of this frame: strips cut to balance its measured costs");
  render->add_option("--frames", renderRequest.frames, "frames A-B of FrameBegin's numbers, one array task per frame and strip");
  render->add_option("args", toolArgs, "shrender options, after --");
  common(render);

  PassRequest passRequest;
  auto* pass = app.add_subcommand("pass", "a shpass pipeline: one array per pass, a frame per element, chained by afterok");
  pass->add_option("file", passRequest.passFile, "pass description (.toml, docs/shpass.md)")->required();
  pass->add_option("--frames", passRequest.frames, "only frames A-B (or N) of the scene's");
  pass->add_option("--force", passRequest.force, "remake this pass even when its files are up to date (repeatable)");
  pass->add_option("args", toolArgs, "more `shpass run` options, after --");
  common(pass);

  std::string dir;
  auto* status = app.add_subcommand("status", "per-task state of a farm folder (exit 0 once merged)");
  status->add_option("dir", dir, "farm folder")->required();
  auto* resume = app.add_subcommand("resume", "submit only the missing tasks and the merge again");
  resume->add_option("dir", dir, "farm folder")->required();
  auto* waitCmd = app.add_subcommand("wait", "wait for a farm folder's merge, resubmitting missing tasks");
  waitCmd->add_option("dir", dir, "farm folder")->required();
  waitCmd->add_option("--timeout", timeout, "give up after this many seconds (0: never)")->check(shl::NonNegative());
  std::string workDir;
  auto* merge = app.add_subcommand("merge-tiles", "(the merge job of a render) stack the strips into the frame");
  merge->add_option("dir", dir, "farm folder")->required();
  merge->add_option("--into", workDir, "folder the whole-frame render would have written into")->required();
  std::vector<int> nodes{1, 2, 4, 8};
  int simTiles = 0;
  double overhead = 0;
  auto* simulate = app.add_subcommand("simulate", "replay a render's measured strip costs: predicted wall times");
  simulate->add_option("dir", dir, "farm folder of a finished render")->required();
  simulate->add_option("--nodes", nodes, "slots (nodes x tasks per node) to predict for")->delimiter(',');
  simulate->add_option("--tiles", simTiles, "strips to cut (default: as measured)");
  simulate->add_option("--overhead", overhead, "seconds added per task (scheduling, start, scene load)")->check(shl::NonNegative());

  return tool.Run(argc, argv, [&]() -> int {
    if (toolDir.empty()) toolDir = OwnDir();
    toolDir = Absolute(toolDir);
    if (*status) return ShowStatus(Absolute(dir), true);
    if (*resume) return Resume(Absolute(dir));
    if (*waitCmd) return Wait(Absolute(dir), timeout);
    if (*merge) return MergeTiles(Absolute(dir), Absolute(workDir));
    if (*simulate) return Simulate(Absolute(dir), nodes, simTiles, overhead);
    job.workDir = std::filesystem::current_path().string();
    std::string extra;
    for (const std::string& a : toolArgs) extra += " " + Quote(a);
    if (*bake) PlanBake(job, input, output, shards, toolDir, extra);
    if (*render) PlanRender(job, renderRequest, toolDir, extra);
    if (*pass) PlanPasses(job, passRequest, toolDir, extra);
    Prepare(job, dryRun, resubmits);
    if (wait && !dryRun) return Wait(job.dir, timeout);
    return 0;
  });
}
