// shfarm: runs shbake and shrender as Slurm job arrays whose merged results
// are bit-identical to a one-machine run (docs/farm.md).
//
//   shfarm bake IN.ptc OUT.ptc --shards N [options] [-- shbake options]
//   shfarm render SCENE.rib --res WxH --tiles N [options] [-- shrender options]
//   shfarm status DIR | resume DIR | wait DIR | simulate DIR --nodes N
//
// A farm job lives in one folder (DIR, default OUT.farm / SCENE.farm) that
// every node sees: the array script and the merge script (the sbatch scripts
// --dry-run prints), tasks/I.cmd (what task I runs), tasks/I.done (written
// only when task I succeeded, with its seconds and attempts), jobs (the
// submitted job ids). The merge job runs after the array with afterok, checks
// that every task is done, and writes the final files atomically, so it never
// merges partial results nor leaves a half-written output. A failing task is
// retried inside its array task (--retries); a task Slurm itself ends
// (scancel, a lost node) fails the array, Slurm cancels the merge, and
// `shfarm resume` (or `wait`, by itself) submits only the missing tasks.
#include <unistd.h>

#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ptc/ptcfile.h"
#include "tools/common/toolmain.h"
#include "tools/shfarm/farmplan.h"

namespace {

namespace fs = std::filesystem;
using shl::ToolError;
using shl::UsageError;

// ---- small helpers ------------------------------------------------------

std::string Quote(const std::string& s) {  // for a POSIX shell
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string Absolute(const std::string& p) { return fs::absolute(fs::path(p)).lexically_normal().string(); }

void WriteText(const fs::path& p, const std::string& text, bool executable = false) {
  const fs::path tmp = p.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw ToolError(p.string() + ": cannot write");
  }
  if (executable) fs::permissions(tmp, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                           fs::perms::others_read | fs::perms::others_exec);
  fs::rename(tmp, p);
}

// Runs a command, returns its standard output; the exit code in *code.
std::string Capture(const std::string& command, int* code) {
  std::string out;
  FILE* f = popen(command.c_str(), "r");
  if (!f) throw ToolError("cannot run: " + command);
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  const int status = pclose(f);
  *code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return out;
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

// The folder of this executable: shbake, shrender and ptcmerge are beside it.
std::string OwnDir() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : self.parent_path().string();
}

// ---- the farm folder ----------------------------------------------------

struct SbatchOptions {
  std::string partition, account, time, mem;
  int cpusPerTask = 1;
  std::vector<std::string> extra;  // --sbatch, verbatim
};

void AddSbatchOptions(CLI::App& app, SbatchOptions& s) {
  app.add_option("--partition,-p", s.partition, "sbatch --partition");
  app.add_option("--account,-A", s.account, "sbatch --account");
  app.add_option("--time", s.time, "sbatch --time (per task)");
  app.add_option("--mem", s.mem, "sbatch --mem (per task)");
  app.add_option("--cpus-per-task,-c", s.cpusPerTask, "sbatch --cpus-per-task; also each task's --threads")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  app.add_option("--sbatch", s.extra, "another sbatch option, verbatim (repeatable: --sbatch=--qos=low)");
}

std::string SbatchHeader(const SbatchOptions& s, const std::string& name, const std::string& log,
                         const std::string& workDir) {
  std::string h = "#!/bin/bash\n#SBATCH --job-name=" + name + "\n#SBATCH --output=" + log +
                  "\n#SBATCH --chdir=" + workDir + "\n#SBATCH --cpus-per-task=" + std::to_string(s.cpusPerTask) +
                  "\n";
  if (!s.partition.empty()) h += "#SBATCH --partition=" + s.partition + "\n";
  if (!s.account.empty()) h += "#SBATCH --account=" + s.account + "\n";
  if (!s.time.empty()) h += "#SBATCH --time=" + s.time + "\n";
  if (!s.mem.empty()) h += "#SBATCH --mem=" + s.mem + "\n";
  for (const std::string& e : s.extra) h += "#SBATCH " + e + "\n";
  return h;
}

// The array script: runs tasks/$SLURM_ARRAY_TASK_ID.cmd up to retries+1
// times; on success records its seconds and attempts in tasks/I.done.
std::string ArrayScript(const SbatchOptions& s, const std::string& dir, const std::string& workDir, int retries) {
  return SbatchHeader(s, "shfarm-" + fs::path(dir).filename().string(), dir + "/logs/task-%a.log", workDir) +
         "# Written by shfarm (docs/farm.md): task $SLURM_ARRAY_TASK_ID of " + dir + "\n"
         "set -u\n"
         "dir=" + Quote(dir) + "\n"
         "i=${SLURM_ARRAY_TASK_ID:?not an array task}\n"
         "[ -f \"$dir/tasks/$i.done\" ] && exit 0\n"
         "for attempt in $(seq 1 " + std::to_string(retries + 1) + "); do\n"
         "  t0=$(date +%s.%N)\n"
         "  bash \"$dir/tasks/$i.cmd\"\n"
         "  rc=$?\n"
         "  if [ $rc -eq 0 ]; then\n"
         "    t1=$(date +%s.%N)\n"
         "    printf 'seconds %s\\nattempts %s\\nhost %s\\n' \"$(awk \"BEGIN { print $t1 - $t0 }\")\" "
         "\"$attempt\" \"$(hostname)\" > \"$dir/tasks/$i.done.tmp\"\n"
         "    mv \"$dir/tasks/$i.done.tmp\" \"$dir/tasks/$i.done\"\n"
         "    exit 0\n"
         "  fi\n"
         "  echo \"shfarm: task $i attempt $attempt failed (exit $rc)\" >&2\n"
         "done\n"
         "exit 1\n";
}

// The merge script: refuses to run on partial results, then merges.
std::string MergeScript(const SbatchOptions& s, const std::string& dir, const std::string& workDir, int tasks,
                        const std::string& mergeCommand) {
  SbatchOptions one = s;
  return SbatchHeader(one, "shfarm-merge-" + fs::path(dir).filename().string(), dir + "/logs/merge.log", workDir) +
         "# Written by shfarm (docs/farm.md): merges the " + std::to_string(tasks) + " tasks of " + dir + "\n"
         "set -eu\n"
         "dir=" + Quote(dir) + "\n"
         "missing=\"\"\n"
         "for i in $(seq 0 " + std::to_string(tasks - 1) + "); do\n"
         "  [ -f \"$dir/tasks/$i.done\" ] || missing=\"$missing $i\"\n"
         "done\n"
         "if [ -n \"$missing\" ]; then echo \"shfarm: not merging, tasks missing:$missing\" >&2; exit 1; fi\n" +
         mergeCommand + "\n"
         "touch \"$dir/merge.done\"\n";
}

struct FarmJob {
  std::string dir, workDir;
  SbatchOptions sbatch;
  int retries = 2;
  std::vector<std::string> taskCommands;
  std::string mergeCommand;
  std::string plan;  // extra lines for DIR/plan (tile bounds)
};

std::vector<int> AllTasks(int n) {
  std::vector<int> v;
  for (int i = 0; i < n; ++i) v.push_back(i);
  return v;
}

std::string IndexList(const std::vector<int>& v) {
  std::string s;
  for (int i : v) s += (s.empty() ? "" : ",") + std::to_string(i);
  return s;
}

// Submits the array (only the given tasks) and the merge after it; records
// the job ids. Returns the merge job's id.
std::string Submit(const std::string& dir, const std::vector<int>& tasks) {
  int code = 0;
  std::string arrayId;
  std::string dependency;
  if (!tasks.empty()) {
    const std::string cmd = "sbatch --parsable --array=" + IndexList(tasks) + " " + Quote(dir + "/array.sh");
    arrayId = Trim(Capture(cmd, &code));
    if (code != 0 || arrayId.empty()) throw ToolError("sbatch failed: " + cmd);
    arrayId = arrayId.substr(0, arrayId.find(';'));
    dependency = " --dependency=afterok:" + arrayId + " --kill-on-invalid-dep=yes";
  }
  const std::string cmd = "sbatch --parsable" + dependency + " " + Quote(dir + "/merge.sh");
  std::string mergeId = Trim(Capture(cmd, &code));
  if (code != 0 || mergeId.empty()) throw ToolError("sbatch failed: " + cmd);
  mergeId = mergeId.substr(0, mergeId.find(';'));
  std::ofstream jobs(dir + "/jobs", std::ios::app);
  if (!arrayId.empty()) jobs << "array " << arrayId << " " << IndexList(tasks) << "\n";
  jobs << "merge " << mergeId << "\n";
  return mergeId;
}

int TaskCount(const std::string& dir) {
  int n = 0;
  while (fs::exists(dir + "/tasks/" + std::to_string(n) + ".cmd")) ++n;
  return n;
}

std::vector<int> MissingTasks(const std::string& dir) {
  std::vector<int> missing;
  for (int i = 0, n = TaskCount(dir); i < n; ++i)
    if (!fs::exists(dir + "/tasks/" + std::to_string(i) + ".done")) missing.push_back(i);
  return missing;
}

// Slurm's state of every job and array task of the folder: "array:I" and
// "merge" -> state of the latest submission that has it.
std::map<std::string, std::string> SlurmStates(const std::string& dir) {
  std::map<std::string, std::string> jobOf;  // job id -> "array" / "merge"
  std::ifstream jobs(dir + "/jobs");
  std::string kind, id, rest;
  std::vector<std::string> order;
  while (jobs >> kind >> id) {
    std::getline(jobs, rest);
    jobOf[id] = kind;
    order.push_back(id);
  }
  std::map<std::string, std::string> states;
  if (order.empty()) return states;
  std::string ids;
  for (const std::string& j : order) ids += (ids.empty() ? "" : ",") + j;
  // -r: one line per array task; -t all: finished jobs too (while Slurm keeps
  // them). A controller that does not answer is asked again: treating it as
  // "nothing running" would submit tasks that are still running a second time.
  // Jobs Slurm has forgotten (MinJobAge) are "Invalid job id": none active.
  std::string out;
  for (int attempt = 0;; ++attempt) {
    int code = 0;
    out = Capture("squeue -h -r -t all -j " + ids + " -o '%A %K %T' 2>&1", &code);
    if (code == 0) break;
    if (out.find("Invalid job id") != std::string::npos) return states;
    if (attempt == 20) throw ToolError("squeue: " + Trim(out));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  std::map<std::string, std::pair<long, std::string>> latest;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream f(line);
    std::string job, task, state;
    if (!(f >> job >> task >> state) || !jobOf.count(job)) continue;
    const std::string key = jobOf[job] == "merge" ? "merge" : "array:" + task;
    const long n = std::atol(job.c_str());
    if (!latest.count(key) || latest[key].first < n) latest[key] = {n, state};
  }
  for (auto& [k, v] : latest) states[k] = v.second;
  return states;
}

bool Terminal(const std::string& state) {
  return state != "PENDING" && state != "RUNNING" && state != "CONFIGURING" && state != "COMPLETING" &&
         state != "SUSPENDED" && state != "REQUEUED" && state != "RESIZING";
}

std::map<std::string, std::string> DoneFields(const std::string& file) {
  std::map<std::string, std::string> f;
  std::ifstream in(file);
  std::string k, v;
  while (in >> k >> v) f[k] = v;
  return f;
}

// ---- making the jobs ----------------------------------------------------

int Prepare(const FarmJob& job, bool dryRun, bool wait, int resubmits) {
  const std::string arrayScript = ArrayScript(job.sbatch, job.dir, job.workDir, job.retries);
  const std::string mergeScript =
      MergeScript(job.sbatch, job.dir, job.workDir, int(job.taskCommands.size()), job.mergeCommand);
  if (dryRun) {
    std::printf("# %s/array.sh, submitted as: sbatch --array=0-%zu %s/array.sh\n%s\n", job.dir.c_str(),
                job.taskCommands.size() - 1, job.dir.c_str(), arrayScript.c_str());
    for (size_t i = 0; i < job.taskCommands.size(); ++i)
      std::printf("# %s/tasks/%zu.cmd\n%s\n", job.dir.c_str(), i, job.taskCommands[i].c_str());
    std::printf("\n# %s/merge.sh, submitted as: sbatch --dependency=afterok:ARRAY --kill-on-invalid-dep=yes "
                "%s/merge.sh\n%s",
                job.dir.c_str(), job.dir.c_str(), mergeScript.c_str());
    return 0;
  }
  if (fs::exists(job.dir + "/jobs"))
    throw ToolError(job.dir + ": a farm job was already submitted from here (shfarm status/resume " + job.dir +
                    ", or remove the folder)");
  fs::create_directories(job.dir + "/tasks");
  fs::create_directories(job.dir + "/logs");
  for (size_t i = 0; i < job.taskCommands.size(); ++i)
    WriteText(job.dir + "/tasks/" + std::to_string(i) + ".cmd", job.taskCommands[i] + "\n");
  WriteText(job.dir + "/array.sh", arrayScript, true);
  WriteText(job.dir + "/merge.sh", mergeScript, true);
  WriteText(job.dir + "/plan", job.plan + "resubmits " + std::to_string(resubmits) + "\n");
  const std::string merge = Submit(job.dir, AllTasks(int(job.taskCommands.size())));
  std::printf("shfarm: %s: %zu tasks submitted, merge job %s\n", job.dir.c_str(), job.taskCommands.size(),
              merge.c_str());
  return 0;
}

std::string ThreadsArg(const SbatchOptions& s) { return " --threads " + std::to_string(s.cpusPerTask); }

// ---- status / resume / wait ---------------------------------------------

int ShowStatus(const std::string& dir, bool print) {
  const int n = TaskCount(dir);
  if (n == 0) throw ToolError(dir + ": not a shfarm folder (no tasks/0.cmd)");
  const auto states = SlurmStates(dir);
  int done = 0;
  for (int i = 0; i < n; ++i) {
    const std::string base = dir + "/tasks/" + std::to_string(i);
    std::string state;
    if (fs::exists(base + ".done")) {
      auto f = DoneFields(base + ".done");
      state = "done " + f["seconds"] + " s, " + f["attempts"] + " attempt(s)";
      ++done;
    } else {
      auto it = states.find("array:" + std::to_string(i));
      state = it != states.end() ? it->second : "not submitted or forgotten by Slurm";
    }
    if (print) std::printf("task %d: %s\n", i, state.c_str());
  }
  const bool merged = fs::exists(dir + "/merge.done");
  auto m = states.find("merge");
  if (print)
    std::printf("merge: %s\n%d of %d tasks done%s\n",
                merged ? "done" : (m != states.end() ? m->second.c_str() : "not submitted"), done, n,
                merged ? ", merged" : "");
  return merged ? 0 : 1;
}

bool Active(const std::string& dir) {
  for (auto& [k, v] : SlurmStates(dir))
    if (!Terminal(v)) return true;
  return false;
}

int Resume(const std::string& dir) {
  if (TaskCount(dir) == 0) throw ToolError(dir + ": not a shfarm folder (no tasks/0.cmd)");
  if (fs::exists(dir + "/merge.done")) {
    std::printf("shfarm: %s: already merged\n", dir.c_str());
    return 0;
  }
  if (Active(dir)) throw ToolError(dir + ": jobs still pending or running (shfarm status " + dir + ")");
  const std::vector<int> missing = MissingTasks(dir);
  const std::string merge = Submit(dir, missing);
  std::printf("shfarm: %s: resubmitted %zu missing task(s)%s, merge job %s\n", dir.c_str(), missing.size(),
              missing.empty() ? "" : (" (" + IndexList(missing) + ")").c_str(), merge.c_str());
  return 0;
}

int PlannedResubmits(const std::string& dir) {
  std::ifstream in(dir + "/plan");
  std::string k;
  int v = 0, r = 0;
  while (in >> k) {
    if (k == "resubmits" && in >> v) r = v;
  }
  return r;
}

// Polls Slurm until the merge finished; resubmits the missing tasks after a
// failed round, at most the planned number of times.
int Wait(const std::string& dir, double timeoutSeconds) {
  int resubmits = PlannedResubmits(dir);
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    if (fs::exists(dir + "/merge.done")) {
      std::printf("shfarm: %s: done\n", dir.c_str());
      return 0;
    }
    if (!Active(dir)) {
      if (resubmits-- <= 0) {
        ShowStatus(dir, true);
        throw ToolError(dir + ": failed (see " + dir + "/logs)");
      }
      Resume(dir);
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (timeoutSeconds > 0 && elapsed > timeoutSeconds) {
      ShowStatus(dir, true);
      throw ToolError(dir + ": not done after " + std::to_string(int(timeoutSeconds)) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
}

// ---- tiles ----------------------------------------------------------------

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
  return Require(shl::farm::RowCostFromStrips(bounds, seconds));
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
    Require(shl::farm::MergeStrips(parts, bounds, out.string()));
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
  const auto balanced = shl::farm::BalancedRows(rowCost, tiles);
  // The thesis' split: 6 bands of rows, each cut into 8 tiles of equal area
  // (the measurement resolves rows, so a band's cost is shared evenly).
  std::vector<int> bands;
  for (int k = 0; k <= 6; ++k) bands.push_back(int(int64_t(rows) * k / 6));
  std::vector<double> thesis;
  for (double c : shl::farm::StripCosts(rowCost, bands))
    for (int j = 0; j < 8; ++j) thesis.push_back(c / 8);
  std::printf("shfarm: %d rows, measured %.3f s of task time in %zu strips; per-task overhead %.2f s\n", rows, total,
              bounds.size() - 1, overhead);
  std::printf("%8s %14s %14s %14s %14s\n", "slots", "ideal", "equal strips", "balanced", "8x6 tiles");
  for (int n : nodes) {
    std::printf("%8d %13.3fs %13.3fs %13.3fs %13.3fs\n", n, total / n + overhead,
                shl::farm::Makespan(shl::farm::StripCosts(rowCost, equal), n, overhead),
                shl::farm::Makespan(shl::farm::StripCosts(rowCost, balanced), n, overhead),
                shl::farm::Makespan(thesis, n, overhead));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  shl::Tool tool("shfarm", "Run shbake and shrender as Slurm job arrays, merged bit-identically (docs/farm.md)");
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
    c->add_option("--tool-dir", toolDir, "where shbake, shrender, ptcmerge and shfarm are (default: beside shfarm)");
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

  std::string rib, res, costsFrom;
  int tiles = 4;
  auto* render = app.add_subcommand("render", "shrender SCENE tiled into row strips by --crop, merged into every display");
  render->add_option("scene", rib, "RIB file")->required();
  render->add_option("--res", res, "WxH pixels (passed to every tile)")->required();
  render->add_option("--tiles,-n", tiles, "array tasks (row strips)")->capture_default_str()->check(CLI::Range(1, 65536));
  render->add_option("--costs-from", costsFrom,
                     "farm folder of an earlier render of this frame: strips cut to balance its measured costs");
  std::string frames;
  render->add_option("--frames", frames, "frames A-B of FrameBegin's numbers, one array task per frame and strip");
  render->add_option("args", toolArgs, "shrender options, after --");
  common(render);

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
    job.workDir = fs::current_path().string();
    std::string extra;
    for (const std::string& a : toolArgs) extra += " " + Quote(a);
    if (*bake) {
      input = Absolute(input), output = Absolute(output);
      if (job.dir.empty()) job.dir = output + ".farm";
      job.dir = Absolute(job.dir);
      auto reader = Require(shl::PtcReader::Open(input));
      const uint64_t points = reader.header().numPoints;
      if (points == 0) throw ToolError(input + ": no points");
      // Every point costs its rays (the same count for all), so equal shards
      // of points are equal in cost; shbake's shards are whole bake batches.
      shards = int(std::min<uint64_t>(uint64_t(shards), points));
      std::string parts;
      for (int i = 0; i < shards; ++i) {
        const std::string shard = job.dir + "/shards/" + std::to_string(i) + ".ptc";
        job.taskCommands.push_back("mkdir -p " + Quote(job.dir + "/shards") + " && exec " +
                                   Quote(toolDir + "/shbake") + " -q" + ThreadsArg(job.sbatch) + " --shard " +
                                   std::to_string(i) + "/" + std::to_string(shards) + extra + " " + Quote(input) +
                                   " " + Quote(shard));
        parts += " " + Quote(shard);
      }
      job.mergeCommand = Quote(toolDir + "/ptcmerge") + " -q" + parts + " -o " + Quote(output);
      std::printf("shfarm: %llu points in %d shards\n", (unsigned long long)points, shards);
    } else {
      rib = Absolute(rib);
      if (job.dir.empty()) job.dir = (fs::path(job.workDir) / fs::path(rib).stem()).string() + ".farm";
      job.dir = Absolute(job.dir);
      int w = 0, h = 0;
      char x = 0;
      std::istringstream r(res);
      if (!(r >> w >> x >> h) || (x != 'x' && x != 'X') || w <= 0 || h <= 0 || w > 65536 || h > 65536)
        throw UsageError("--res: expected WxH, got '" + res + "'");
      std::vector<double> rowCost(size_t(h), 1.0);  // uniform until measured
      if (!costsFrom.empty()) rowCost = MeasuredRowCost(Absolute(costsFrom), h);
      const std::vector<int> bounds = shl::farm::BalancedRows(rowCost, tiles);
      tiles = int(bounds.size()) - 1;
      job.plan = "bounds";
      for (int y : bounds) job.plan += " " + std::to_string(y);
      job.plan += "\n";
      // Frames of a sequence: one task per frame and strip (task f * tiles + k);
      // without --frames every task renders all frames of its strip.
      std::vector<std::string> frameArgs{""};
      if (!frames.empty()) {
        int a = 0, b = 0;
        char dash = 0, extraChar = 0;
        std::istringstream f(frames);
        if (!(f >> a >> dash >> b) || dash != '-' || (f >> extraChar) || a > b || b - a >= 100000)
          throw UsageError("--frames: expected A-B (A <= B), got '" + frames + "'");
        frameArgs.clear();
        for (int n = a; n <= b; ++n) frameArgs.push_back(" --frames " + std::to_string(n));
      }
      for (const std::string& frameArg : frameArgs)
        for (int k = 0; k < tiles; ++k) {
          char crop[96];
          // Row y0 starts at fraction y0/h: shrender's ceil(h * f) gives back y0.
          std::snprintf(crop, sizeof crop, " --crop 0 1 %.9g %.9g", double(bounds[k]) / h,
                        double(bounds[k + 1]) / h);
          // Strip k of every frame writes into tiles/k (each frame its own
          // files, each file written whole or not at all, so a retry just
          // writes it again).
          const std::string tileDir = job.dir + "/tiles/" + std::to_string(k);
          job.taskCommands.push_back("mkdir -p " + Quote(tileDir) + " && exec " + Quote(toolDir + "/shrender") +
                                     " -q" + ThreadsArg(job.sbatch) + " --res " + res + crop + frameArg +
                                     " --exr-float --output-dir " + Quote(tileDir) + extra + " " + Quote(rib));
        }
      job.mergeCommand =
          Quote(toolDir + "/shfarm") + " -q merge-tiles " + Quote(job.dir) + " --into " + Quote(job.workDir);
      std::printf("shfarm: %zu frame task(s) of %dx%d pixels in %d strips (rows", frameArgs.size(), w, h, tiles);
      for (int y : bounds) std::printf(" %d", y);
      std::printf(")\n");
    }
    Prepare(job, dryRun, wait, resubmits);
    if (wait && !dryRun) return Wait(job.dir, timeout);
    return 0;
  });
}
