#include "tools/common/toolmain.h"

#include <cstdio>
#include <mutex>

#include "util/parallel.h"
#include "util/progress.h"

namespace shl {

namespace {

class ToolErrorHandler final : public ErrorHandler {
 public:
  ToolErrorHandler(std::string tool, std::atomic<int>& errors) : tool_(std::move(tool)), errors_(errors) {}
  void Report(const Diagnostic& d) override {
    if (d.severity >= Severity::Error) ++errors_;
    std::lock_guard<std::mutex> lock(mutex_);
    std::fprintf(stderr, "%s: %s\n", tool_.c_str(), d.ToString().c_str());
  }

 private:
  std::string tool_;
  std::atomic<int>& errors_;
  std::mutex mutex_;
};

}  // namespace

void Require(const Status& s) {
  if (!s) throw ToolError(s.message());
}

Tool::Tool(std::string name, std::string description) : name_(name), app_(description, name) {
  app_.add_option("--threads", threads_, "worker threads (0 = all cores)")->capture_default_str();
  app_.add_flag("-q,--quiet", quiet_, "no progress bars");
}

int Tool::Run(int argc, char** argv, const std::function<int()>& body) {
  try {
    app_.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app_.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app_.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app_.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s (see %s --help)\n", name_.c_str(), e.what(), name_.c_str());
    return 2;
  }
  ToolErrorHandler handler(name_, errors_);
  ScopedErrorHandler scoped(&handler);
  ThreadLimit limit(threads_);
  ProgressBar::SetGloballyDisabled(quiet_);
  try {
    return body();
  } catch (const ToolError& e) {
    std::fprintf(stderr, "%s: %s\n", name_.c_str(), e.what());
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s (see %s --help)\n", name_.c_str(), e.what(), name_.c_str());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: out of memory\n", name_.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", name_.c_str(), e.what());
  }
  return 1;
}

}  // namespace shl
