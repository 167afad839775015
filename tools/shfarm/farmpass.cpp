#include "tools/shfarm/farmpass.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "tools/common/toolmain.h"
#include "tools/shfarm/farmshell.h"

namespace shl::farm {
namespace {

namespace fs = std::filesystem;

struct PassInfo {
  std::string name, kind;
  std::vector<std::string> inputs;
};

struct PassList {
  int first = 1, last = 1;
  std::vector<PassInfo> passes;  // dependency order
};

// What `shpass passes FILE` prints: "frames A B", then "pass NAME KIND INPUTS...".
PassList AskShpass(const std::string& shpass, const std::string& file) {
  int code = 0;
  const std::string out = Capture(Quote(shpass) + " passes " + Quote(file), &code);
  if (code != 0) throw ToolError(file + ": shpass could not read it (shpass passes " + file + ")");
  PassList list;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream f(line);
    std::string what;
    f >> what;
    if (what == "frames") {
      f >> list.first >> list.last;
    } else if (what == "pass") {
      PassInfo p;
      f >> p.name >> p.kind;
      for (std::string in; f >> in;) p.inputs.push_back(in);
      list.passes.push_back(p);
    }
  }
  if (list.passes.empty()) throw ToolError(file + ": no passes");
  return list;
}

// The passes p reads, directly or through others.
std::set<std::string> Upstream(const std::map<std::string, const PassInfo*>& byName, const PassInfo& p) {
  std::set<std::string> seen;
  std::vector<std::string> todo = p.inputs;
  while (!todo.empty()) {
    const std::string n = todo.back();
    todo.pop_back();
    if (!seen.insert(n).second) continue;
    if (auto it = byName.find(n); it != byName.end()) todo.insert(todo.end(), it->second->inputs.begin(), it->second->inputs.end());
  }
  return seen;
}

// The (pass, frame) pairs `shpass plan` would run: its lines are
// "run|skip LABEL WHY" with LABEL "PASS [LIGHT] [STEP] frame N".
std::set<std::pair<std::string, int>> ToRun(const std::string& shpass, const std::string& file, int first, int last,
                                            const std::vector<std::string>& force) {
  std::string cmd = Quote(shpass) + " plan " + Quote(file) + " --frames " + std::to_string(first) + "-" +
                    std::to_string(last);
  for (const std::string& f : force) cmd += " --force " + Quote(f);
  int code = 0;
  const std::string out = Capture(cmd, &code);
  if (code != 0) throw ToolError(file + ": shpass plan failed (" + cmd + ")");
  std::set<std::pair<std::string, int>> run;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream f(line);
    std::string verdict, pass, word;
    if (!(f >> verdict >> pass) || verdict != "run") continue;
    while (f >> word && word != "frame") {
    }
    int frame = 0;
    if (f >> frame) run.insert({pass, frame});
  }
  return run;
}

void ParseFrames(const std::string& text, const PassList& list, int* first, int* last) {
  *first = list.first, *last = list.last;
  if (text.empty()) return;
  int a = 0, b = 0;
  char dash = 0, extra = 0;
  std::istringstream f(text);
  if (!(f >> a)) throw UsageError("--frames: expected A-B or N, got '" + text + "'");
  b = a;
  if (f >> dash && (dash != '-' || !(f >> b) || (f >> extra)))
    throw UsageError("--frames: expected A-B or N, got '" + text + "'");
  if (a > b || a < list.first || b > list.last)
    throw UsageError("--frames " + text + ": outside the scene's frames " + std::to_string(list.first) + "-" +
                     std::to_string(list.last));
  *first = a, *last = b;
}

}  // namespace

void PlanPasses(FarmJob& job, const PassRequest& r, const std::string& toolDir, const std::string& extraArgs) {
  const std::string file = Absolute(r.passFile);
  const std::string shpass = ToolPath(toolDir, "shpass");
  if (job.dir.empty()) job.dir = (fs::path(job.workDir) / fs::path(file).stem()).string() + ".farm";
  job.dir = Absolute(job.dir);
  const PassList list = AskShpass(shpass, file);
  std::map<std::string, const PassInfo*> byName;
  for (const PassInfo& p : list.passes) byName[p.name] = &p;
  for (const std::string& n : r.force)
    if (!byName.count(n)) throw UsageError("--force " + n + ": no such pass in " + file);
  int first = 0, last = 0;
  ParseFrames(r.frames, list, &first, &last);

  // What is up to date now (shpass' own make rule over the whole chain)
  // is marked done and never submitted: a relit pipeline runs only the
  // passes the light reaches.
  const std::set<std::pair<std::string, int>> toRun = ToRun(shpass, file, first, last, r.force);
  job.stages.clear();
  for (const PassInfo& p : list.passes) {
    Stage stage;
    stage.name = "pass-" + p.name;
    stage.perTask = true;  // frame f of P needs frame f of what P reads, no more
    for (const std::string& in : p.inputs) stage.after.push_back("pass-" + in);
    // The task remakes only its own pass: what it reads was made by the
    // arrays it runs after, so it is reused (shpass checks it exists).
    std::string reuse;
    for (const std::string& u : Upstream(byName, p)) reuse += " --reuse " + Quote(u);
    const std::string force = std::find(r.force.begin(), r.force.end(), p.name) != r.force.end()
                                  ? " --force " + Quote(p.name)
                                  : "";
    for (int frame = first; frame <= last; ++frame) {
      stage.tasks.push_back("exec " + Quote(shpass) + " -q" + ThreadsArg(job.sbatch) + " run " + Quote(file) +
                            " --pass " + Quote(p.name) + " --frames " + std::to_string(frame) + reuse + force +
                            extraArgs);
      stage.labels.push_back(p.name + " frame " + std::to_string(frame));
      stage.upToDate.push_back(!toRun.count({p.name, frame}));
    }
    job.stages.push_back(stage);
  }
  // Nothing to merge: every task kept its files itself. The merge job only
  // confirms, after every array succeeded, that each task is done.
  job.mergeCommand = "true";
  std::printf("shfarm: %zu pass(es) x %d frame(s) of %s: one array per pass, %zu task(s) to run\n",
              list.passes.size(), last - first + 1, file.c_str(), toRun.size());
}

}  // namespace shl::farm
