// The state shared by every source of requests (RIB parser, C API): the
// declaration dictionary, block nesting, the attributes that size parameter
// lists (Basis steps, ColorSamples), archive resolution and the error policy.
// Sources build an RiRequest and Submit() it; the frontend checks it, updates
// its state and delivers it to the target.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "renderer/ri/requests.h"
#include "renderer/ri/target.h"

namespace shl::ri {

class Lexer;

// RISpec's RiErrorHandler choices: RiErrorIgnore, RiErrorPrint, RiErrorAbort.
enum class ErrorPolicy { Ignore, Print, Abort };

struct FrontendOptions {
  // ReadArchive and inline archives (ArchiveBegin/End) are resolved by the
  // frontend: the target sees the archive's requests instead. Off: the target
  // sees ReadArchive / ArchiveBegin / ArchiveEnd themselves (catrib default).
  bool expandArchives = true;
  // Also replace Procedural "DelayedReadArchive" by the archive's contents.
  bool expandDelayedReadArchive = false;
  // ReadArchive may open files (off in the fuzz target).
  bool allowFiles = true;
  // Comments reach the target as ArchiveRecord "comment" / "structure".
  bool keepComments = true;
  ErrorPolicy policy = ErrorPolicy::Print;
  // Errors printed (through util/error.h); the rest are counted and
  // Finish() reports how many there were in one more line. 0: no limit.
  int maxReportedErrors = 20;
  // Limits that keep hostile input bounded.
  int maxArchiveDepth = 32;
  int maxBlockDepth = 10000;
  size_t maxFileBytes = size_t(1) << 34;  // per file, after gunzip
  // What expanding ReadArchive (file or inline archives, at any depth) may
  // deliver in total, counted as requests plus their values: archives that
  // each read the next one twice multiply without bound. 5e8 is about 2 GB
  // of floats, more than a production frame reads through archives; past
  // it parsing stops with an error at the ReadArchive being expanded. Tools
  // let users raise it with --max-expanded.
  size_t maxExpandedValues = 500'000'000;
};

class Frontend {
 public:
  Frontend(RiTarget& target, FrontendOptions options = {});
  ~Frontend();

  // Checks r, applies it to the state and delivers it (or expands it).
  // Problems are reported through Error(); a bad request is not delivered.
  void Submit(const RiRequest& r, const SourceLocation& where);
  // Reports a problem with request name (may be empty) at where.
  void Error(const SourceLocation& where, std::string_view request, std::string_view message);
  // A problem that does not stop the request (an unknown Attribute or
  // Option parameter, skipped): printed once per distinct message unless
  // the policy is "ignore"; not an error.
  void Warn(const SourceLocation& where, std::string_view request, std::string_view message);
  // Comments gathered by a lexer: delivered as ArchiveRecord if kept.
  void Comment(bool structural, std::string_view text, const SourceLocation& where);

  // Parses a RIB file / buffer into this frontend (what ReadArchive does).
  // Files are read in chunks (gzip inflated as read) whatever their size;
  // path "-" is standard input, named "<stdin>" in messages.
  void ParseFile(const std::string& path, const SourceLocation& from);
  void ParseBuffer(std::string_view bytes, const std::string& name);
  // At the end of input: reports blocks left open, and how many errors
  // were not printed (beyond maxReportedErrors).
  void Finish();

  // The parser's view of the state.
  const Dictionary& Dict() const { return dict_; }
  int ColorSamples() const { return nColor_; }
  bool Aborted() const { return aborted_; }
  int ErrorCount() const { return errors_; }
  // The first error as a failed Status (ok if there was none).
  Status Result() const;
  const FrontendOptions& Options() const { return options_; }
  RiTarget& Target() { return target_; }

  // Path of archive `name` as ReadArchive resolves it: absolute as is, else
  // beside the including file, then in each directory of Option
  // "searchpath" "archive" (':'-separated, '&' = the previous path). Empty
  // if no such regular file exists.
  std::string ResolveArchive(std::string_view name, const std::string& includingFile) const;

  // ClassCounts for a primitive request (all 1 for other requests); false
  // with a reason if its arguments are inconsistent.
  bool Counts(const RiRequest& r, ClassCounts* counts, std::string* why) const;

 private:
  struct Block {
    RequestId opener;
    SourceLocation where;
  };
  struct Recorded {
    RiRequest request;
    SourceLocation where;
  };
  bool CheckBlocks(const RiRequest& r, const SourceLocation& where);
  bool CheckMotion(const RiRequest& r, const SourceLocation& where);
  bool Validate(const RiRequest& r, std::string* why);
  void ApplyState(const RiRequest& r);
  void ReadArchive(const std::string& name, const SourceLocation& where);
  void DeliverNow(const RiRequest& r, const SourceLocation& where);
  bool CountExpanded(const RiRequest& r);
  void Stop(const SourceLocation& where, std::string_view request, std::string_view message);

  RiTarget& target_;
  FrontendOptions options_;
  Dictionary dict_;
  int nColor_ = 3;
  struct Steps {
    int u = 3, v = 3;
  };
  std::vector<Steps> steps_{Steps{}};
  std::vector<Block> blocks_;
  std::string archiveSearchPath_;
  std::vector<std::string> archiveStack_;  // files and inline archives being read
  struct ArchiveBody {
    std::vector<Recorded> requests;
  };
  // Shared so a replay keeps its body alive while the archive is redefined.
  std::map<std::string, std::shared_ptr<const ArchiveBody>> inlineArchives_;
  std::shared_ptr<ArchiveBody> recording_;  // inside ArchiveBegin while expanding
  std::string recordingName_;
  int recordDepth_ = 0;
  // The ReadArchive requests being expanded, outermost first, and what
  // they delivered so far (requests plus values).
  std::vector<SourceLocation> archiveCalls_;
  size_t expanded_ = 0;
  // Inside MotionBegin: the times given, the request being moved, how many.
  size_t motionTimes_ = 0, motionCount_ = 0;
  RequestId motionRequest_ = RequestId::Count;
  int errors_ = 0, reported_ = 0, unreported_ = 0;
  SourceLocation firstUnreported_;  // where the errors not shown begin
  bool aborted_ = false;
  Status first_;
  std::set<std::string> warned_;  // warnings already printed
};

}  // namespace shl::ri
