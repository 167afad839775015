// shpass: runs the passes of a pass description (TOML) on a RIB scene: the
// three-pass SH pipeline of thesis chapter 5 (RenderSH, BakeSHLighting,
// MakeSH, final) and the baselines of its tables 6.4/6.5 (ray-traced and
// point-based ambient occlusion, depth-map shadows, area lights), each pass
// made only when its files are out of date, like make (docs/shpass.md).
//   shpass run FILE [--pass NAME]... [--frames A-B] [--reuse NAME]... [--force NAME]...
//   shpass plan FILE [same options]      what would run and why
//   shpass rib FILE --pass NAME [-o F]   the RIB of a pass, for inspection or another renderer
//   shpass passes FILE                   the passes and what they read, for shfarm pass
#include <unistd.h>

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "tools/common/toolmain.h"
#include "tools/shpass/jobs.h"
#include "tools/shpass/passfile.h"
#include "tools/shpass/run.h"
#include "util/atomicfile.h"

namespace {

namespace fs = std::filesystem;
using namespace shl::shpass;

// A sibling tool: $SHPASS_<NAME> if set, else beside this executable (an
// installation), in the build tree's tools/<name>/, else found on PATH.
std::string SiblingTool(const std::string& name, const char* variable) {
  if (const char* v = std::getenv(variable); v && *v) return v;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& p : {self.parent_path() / name, self.parent_path().parent_path() / name / name})
      if (fs::is_regular_file(p, ec) && access(p.c_str(), X_OK) == 0) return p.string();
  }
  return name;
}

void ParseFrames(const std::string& text, const PassFile& f, int* first, int* last) {
  *first = f.firstFrame;
  *last = f.lastFrame;
  if (text.empty()) return;
  int a = 0, b = 0, used = 0;
  if (std::sscanf(text.c_str(), "%d-%d%n", &a, &b, &used) == 2 && used == int(text.size())) {
  } else if (std::sscanf(text.c_str(), "%d%n", &a, &used) == 1 && used == int(text.size())) {
    b = a;
  } else {
    throw shl::UsageError("--frames: expected A-B or N, got '" + text + "'");
  }
  if (a > b || a < f.firstFrame || b > f.lastFrame)
    throw shl::UsageError("--frames " + text + ": outside the scene's frames " + std::to_string(f.firstFrame) + "-" +
                          std::to_string(f.lastFrame));
  *first = a;
  *last = b;
}

// For `shfarm pass` (docs/farm.md), which runs each pass of each frame as a
// task of its own: the scene's frames, then one line per pass in dependency
// order, "pass NAME KIND [PASSES IT READS]".
void PrintPasses(const PassFile& f) {
  std::printf("frames %d %d\n", f.firstFrame, f.lastFrame);
  for (const Pass& p : f.passes) {
    std::printf("pass %s %s", p.name.c_str(), PassKindName(p.kind));
    for (const std::string& input : p.inputs) std::printf(" %s", input.c_str());
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  shl::Tool tool("shpass", "Run the SH pipeline's passes (and the baselines') of a pass file on a RIB scene");
  auto& app = tool.app();
  app.require_subcommand(1);
  app.fallthrough();  // -q and --threads also after the subcommand
  std::string file, frames, ribOut;
  std::vector<std::string> passes, reuse, force;
  CLI::App* run = app.add_subcommand("run", "make every pass (or those asked for) whose files are out of date");
  CLI::App* plan = app.add_subcommand("plan", "print what run would do and why, run nothing");
  CLI::App* rib = app.add_subcommand("rib", "write the RIB of a pass (standard output, or -o FILE)");
  for (CLI::App* sub : {run, plan, rib}) {
    sub->add_option("file", file, "pass description (.toml)")->required();
    sub->add_option("--frames", frames, "only frames A-B (or N) of the scene's");
  }
  for (CLI::App* sub : {run, plan}) {
    sub->add_option("--pass", passes, "only this pass and the passes it reads (repeatable)");
    sub->add_option("--reuse", reuse, "never remake this pass' files, use them as they are (repeatable)");
    sub->add_option("--force", force, "remake this pass even when its files are up to date (repeatable)");
  }
  rib->add_option("--pass", passes, "the pass")->required()->expected(1);
  rib->add_option("-o,--output", ribOut, "write the RIB here instead of standard output");
  CLI::App* passList = app.add_subcommand("passes", "list the passes in order with the passes each reads (for shfarm)");
  passList->add_option("file", file, "pass description (.toml)")->required();

  return tool.Run(argc, argv, [&] {
    const PassFile f = shl::Require(LoadPassFile(file));
    if (passList->parsed()) {
      PrintPasses(f);
      return 0;
    }
    int first = 0, last = 0;
    ParseFrames(frames, f, &first, &last);
    const std::vector<Job> jobs = MakeJobs(f, first, last);

    if (rib->parsed()) {
      if (!f.Find(passes[0])) throw shl::ToolError(f.path + ": no pass named '" + passes[0] + "'");
      std::string text;
      for (const Job& j : jobs)
        if (j.pass == passes[0])
          text += (j.runner == Job::Runner::Render ? "" : "# brickmake ") + j.recipe([](const std::string& n) { return n; });
      if (ribOut.empty()) {
        std::fwrite(text.data(), 1, text.size(), stdout);
        return 0;
      }
      shl::AtomicFile out;
      shl::Require(out.Open(ribOut));
      shl::Require(out.Write(text.data(), text.size()));
      shl::Require(out.Commit());
      return 0;
    }

    RunOptions o;
    o.passes = passes;
    o.reuse = {reuse.begin(), reuse.end()};
    o.force = {force.begin(), force.end()};
    for (const std::string& n : o.reuse)
      if (o.force.count(n)) throw shl::UsageError("--reuse and --force both name '" + n + "'");
    o.shrender = SiblingTool("shrender", "SHPASS_SHRENDER");
    o.brickmake = SiblingTool("brickmake", "SHPASS_BRICKMAKE");
    o.threads = tool.threads();
    o.quiet = tool.quiet();

    if (plan->parsed()) {
      const std::vector<Decision> d = shl::Require(Plan(f, jobs, o));
      for (size_t i = 0; i < jobs.size(); ++i)
        std::printf("%-6s %-40s %s\n", d[i].run ? "run" : "skip", jobs[i].Label().c_str(), d[i].why.c_str());
      return 0;
    }
    int ran = 0;
    shl::Require(Run(f, jobs, o, &ran));
    tool.Summary("shpass: %d job%s run, %zu up to date or skipped; files in %s\n", ran, ran == 1 ? "" : "s",
                 jobs.size() - size_t(ran), f.outputDir.c_str());
    return 0;
  });
}
