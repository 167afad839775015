#include "tools/shfarm/farmfolder.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "tools/common/toolmain.h"
#include "tools/shfarm/farmshell.h"

namespace shl::farm {
namespace {

namespace fs = std::filesystem;

// ---- the scripts ----------------------------------------------------------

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
// --requeue: a task whose node is lost is queued again by Slurm itself (a
// task that already finished on it finds its .done and exits).
std::string ArrayScript(const SbatchOptions& s, const std::string& stageDir, const std::string& workDir,
                        int retries) {
  return SbatchHeader(s, "shfarm-" + fs::path(stageDir).filename().string(), stageDir + "/logs/task-%a.log",
                      workDir) +
         "#SBATCH --requeue\n"
         "# Written by shfarm (docs/farm.md): task $SLURM_ARRAY_TASK_ID of " + stageDir + "\n"
         "set -u\n"
         "dir=" + Quote(stageDir) + "\n"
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

std::string StageDir(const std::string& dir, const std::string& stage) {
  return stage == "." ? dir : dir + "/" + stage;
}

// The merge script: refuses to run on partial results, then merges.
std::string MergeScript(const FarmJob& job) {
  std::string checks;
  size_t tasks = 0;
  for (const Stage& s : job.stages) {
    checks += "for i in $(seq 0 " + std::to_string(int(s.tasks.size()) - 1) + "); do\n  [ -f " +
              Quote(StageDir(job.dir, s.name) + "/tasks/") + "\"$i.done\" ] || missing=\"$missing " +
              (s.name == "." ? "" : s.name + ":") + "$i\"\ndone\n";
    tasks += s.tasks.size();
  }
  return SbatchHeader(job.sbatch, "shfarm-merge-" + fs::path(job.dir).filename().string(), job.dir + "/logs/merge.log",
                      job.workDir) +
         "# Written by shfarm (docs/farm.md): merges the " + std::to_string(tasks) + " tasks of " + job.dir + "\n"
         "set -eu\n"
         "dir=" + Quote(job.dir) + "\n"
         "missing=\"\"\n" + checks +
         "if [ -n \"$missing\" ]; then echo \"shfarm: not merging, tasks missing:$missing\" >&2; exit 1; fi\n" +
         job.mergeCommand + "\n"
         "touch \"$dir/merge.done\"\n";
}

// ---- the folder's state ---------------------------------------------------

struct StageInfo {
  std::string name, dir;
  std::string mode = "afterok";  // or "aftercorr"
  std::vector<std::string> after;
};

std::vector<StageInfo> Stages(const std::string& dir) {
  std::vector<StageInfo> stages;
  std::ifstream in(dir + "/stages");
  for (std::string line; std::getline(in, line);) {
    std::istringstream f(line);
    StageInfo s;
    if (!(f >> s.name >> s.mode)) continue;
    for (std::string a; f >> a;) s.after.push_back(a);
    s.dir = StageDir(dir, s.name);
    stages.push_back(s);
  }
  if (stages.empty()) stages.push_back({".", dir, "afterok", {}});  // a folder of one array
  return stages;
}

std::vector<std::string> Labels(const std::string& stageDir) {
  std::vector<std::string> labels;
  std::ifstream in(stageDir + "/labels");
  for (std::string line; std::getline(in, line);) labels.push_back(line);
  return labels;
}

std::vector<int> MissingTasks(const std::string& stageDir) {
  std::vector<int> missing;
  for (int i = 0, n = TaskCount(stageDir); i < n; ++i)
    if (!fs::exists(stageDir + "/tasks/" + std::to_string(i) + ".done")) missing.push_back(i);
  return missing;
}

std::string IndexList(const std::vector<int>& v) {
  std::string s;
  for (int i : v) s += (s.empty() ? "" : ",") + std::to_string(i);
  return s;
}

std::string SubmittedId(const std::string& cmd) {
  int code = 0;
  std::string id = Trim(Capture(cmd, &code));
  if (code != 0 || id.empty()) throw ToolError("sbatch failed: " + cmd);
  return id.substr(0, id.find(';'));
}

std::string Dependency(const std::vector<std::string>& ids, const std::string& mode = "afterok") {
  if (ids.empty()) return "";
  std::string d = " --dependency=" + mode;
  for (const std::string& id : ids) d += ":" + id;
  return d + " --kill-on-invalid-dep=yes";
}

// One round: the missing tasks of every stage, each stage's array after the
// arrays submitted in this round for the stages it names (a stage with
// nothing missing is complete: nothing to wait for; with aftercorr, Slurm
// lets a task whose counterpart was not submitted start at once, which is
// right: that counterpart is done), then the merge after all of them.
// Returns the merge job's id.
std::string Submit(const std::string& dir) {
  std::map<std::string, std::string> submitted;  // stage -> array job id
  std::vector<std::string> all;
  for (const StageInfo& s : Stages(dir)) {
    const std::vector<int> tasks = MissingTasks(s.dir);
    if (tasks.empty()) continue;
    std::vector<std::string> deps;
    for (const std::string& a : s.after)
      if (submitted.count(a)) deps.push_back(submitted[a]);
    const std::string id =
        SubmittedId("sbatch --parsable --array=" + IndexList(tasks) + Dependency(deps, s.mode) + " " +
                                         Quote(s.dir + "/array.sh"));
    std::ofstream(s.dir + "/jobs", std::ios::app) << "array " << id << " " << IndexList(tasks) << "\n";
    submitted[s.name] = id;
    all.push_back(id);
  }
  const std::string merge = SubmittedId("sbatch --parsable" + Dependency(all) + " " + Quote(dir + "/merge.sh"));
  std::ofstream(dir + "/jobs", std::ios::app) << "merge " << merge << "\n";
  return merge;
}

// Slurm's state of every job and array task recorded in folder/jobs:
// "array:I" and "merge" -> state of the latest submission that has it.
std::map<std::string, std::string> SlurmStates(const std::string& folder) {
  std::map<std::string, std::string> jobOf;  // job id -> "array" / "merge"
  std::ifstream jobs(folder + "/jobs");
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
    out = Capture("squeue -h -r -t all -j " + ids + " -o '%F %K %T' 2>&1", &code);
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

// Whether any job of the folder (any stage, the merge) is pending or running.
bool Active(const std::string& dir) {
  std::set<std::string> folders{dir};
  for (const StageInfo& s : Stages(dir)) folders.insert(s.dir);
  for (const std::string& folder : folders)
    for (auto& [k, v] : SlurmStates(folder))
      if (!Terminal(v)) return true;
  return false;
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

void RequireFarmFolder(const std::string& dir) {
  if (TaskCount(Stages(dir)[0].dir) == 0) throw ToolError(dir + ": not a shfarm folder (no tasks/0.cmd)");
}

}  // namespace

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

std::string ThreadsArg(const SbatchOptions& s) { return " --threads " + std::to_string(s.cpusPerTask); }

int TaskCount(const std::string& stageDir) {
  int n = 0;
  while (fs::exists(stageDir + "/tasks/" + std::to_string(n) + ".cmd")) ++n;
  return n;
}

std::map<std::string, std::string> DoneFields(const std::string& doneFile) {
  std::map<std::string, std::string> f;
  std::ifstream in(doneFile);
  std::string k, v;
  while (in >> k >> v) f[k] = v;
  return f;
}

void Prepare(const FarmJob& job, bool dryRun, int resubmits) {
  const std::string mergeScript = MergeScript(job);
  if (dryRun) {
    for (const Stage& s : job.stages) {
      const std::string sd = StageDir(job.dir, s.name);
      std::string deps;
      for (const std::string& a : s.after)
        deps += (deps.empty() ? std::string(" --dependency=") + (s.perTask ? "aftercorr" : "afterok") + ":" : ":") + a;
      std::printf("# %s/array.sh, submitted as: sbatch --array=0-%zu%s %s/array.sh\n%s\n", sd.c_str(),
                  s.tasks.size() - 1, deps.c_str(), sd.c_str(),
                  ArrayScript(job.sbatch, sd, job.workDir, job.retries).c_str());
      for (size_t i = 0; i < s.tasks.size(); ++i)
        std::printf("# %s/tasks/%zu.cmd\n%s\n", sd.c_str(), i, s.tasks[i].c_str());
    }
    std::printf("\n# %s/merge.sh, submitted as: sbatch --dependency=afterok:ARRAYS --kill-on-invalid-dep=yes "
                "%s/merge.sh\n%s",
                job.dir.c_str(), job.dir.c_str(), mergeScript.c_str());
    return;
  }
  if (fs::exists(job.dir + "/jobs"))
    throw ToolError(job.dir + ": a farm job was already submitted from here (shfarm status/resume " + job.dir +
                    ", or remove the folder)");
  fs::create_directories(job.dir + "/logs");
  std::string stages;
  size_t tasks = 0;
  for (const Stage& s : job.stages) {
    const std::string sd = StageDir(job.dir, s.name);
    fs::create_directories(sd + "/tasks");
    fs::create_directories(sd + "/logs");
    for (size_t i = 0; i < s.tasks.size(); ++i) {
      const std::string base = sd + "/tasks/" + std::to_string(i);
      WriteText(base + ".cmd", s.tasks[i] + "\n");
      if (i < s.upToDate.size() && s.upToDate[i]) WriteText(base + ".done", "seconds 0\nattempts 0\nuptodate 1\n");
    }
    WriteText(sd + "/array.sh", ArrayScript(job.sbatch, sd, job.workDir, job.retries), true);
    std::string labels;
    for (const std::string& l : s.labels) labels += l + "\n";
    if (!labels.empty()) WriteText(sd + "/labels", labels);
    stages += s.name + (s.perTask ? " aftercorr" : " afterok");
    for (const std::string& a : s.after) stages += " " + a;
    stages += "\n";
    tasks += s.tasks.size();
  }
  WriteText(job.dir + "/stages", stages);
  WriteText(job.dir + "/merge.sh", mergeScript, true);
  WriteText(job.dir + "/plan", job.plan + "resubmits " + std::to_string(resubmits) + "\n");
  const std::string merge = Submit(job.dir);
  std::printf("shfarm: %s: %zu tasks in %zu array(s) submitted, merge job %s\n", job.dir.c_str(), tasks,
              job.stages.size(), merge.c_str());
}

int ShowStatus(const std::string& dir, bool print) {
  RequireFarmFolder(dir);
  int done = 0, total = 0;
  for (const StageInfo& s : Stages(dir)) {
    const auto states = SlurmStates(s.dir);
    const std::vector<std::string> labels = Labels(s.dir);
    for (int i = 0, n = TaskCount(s.dir); i < n; ++i, ++total) {
      const std::string base = s.dir + "/tasks/" + std::to_string(i);
      std::string state;
      if (fs::exists(base + ".done")) {
        auto f = DoneFields(base + ".done");
        state = f.count("uptodate") ? "up to date, not run"
                                    : "done " + f["seconds"] + " s, " + f["attempts"] + " attempt(s)";
        ++done;
      } else {
        auto it = states.find("array:" + std::to_string(i));
        state = it != states.end() ? it->second : "not submitted or forgotten by Slurm";
      }
      const std::string label = size_t(i) < labels.size() && !labels[i].empty() ? labels[i] : "task " + std::to_string(i);
      if (print) std::printf("%s: %s\n", label.c_str(), state.c_str());
    }
  }
  const bool merged = fs::exists(dir + "/merge.done");
  const auto states = SlurmStates(dir);
  auto m = states.find("merge");
  if (print)
    std::printf("merge: %s\n%d of %d tasks done%s\n",
                merged ? "done" : (m != states.end() ? m->second.c_str() : "not submitted"), done, total,
                merged ? ", merged" : "");
  return merged ? 0 : 1;
}

int Resume(const std::string& dir) {
  RequireFarmFolder(dir);
  if (fs::exists(dir + "/merge.done")) {
    std::printf("shfarm: %s: already merged\n", dir.c_str());
    return 0;
  }
  if (Active(dir)) throw ToolError(dir + ": jobs still pending or running (shfarm status " + dir + ")");
  std::string missing;
  size_t count = 0;
  for (const StageInfo& s : Stages(dir)) {
    const std::vector<int> m = MissingTasks(s.dir);
    if (m.empty()) continue;
    missing += (missing.empty() ? "" : "; ") + (s.name == "." ? "" : s.name + " ") + IndexList(m);
    count += m.size();
  }
  const std::string merge = Submit(dir);
  std::printf("shfarm: %s: resubmitted %zu missing task(s)%s, merge job %s\n", dir.c_str(), count,
              missing.empty() ? "" : (" (" + missing + ")").c_str(), merge.c_str());
  return 0;
}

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

}  // namespace shl::farm
