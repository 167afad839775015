// The state shared by every source of requests (RIB parser, C API): the
// declaration dictionary, block nesting, the attributes that size parameter
// lists (Basis steps, ColorSamples), archive resolution and the error policy.
// Sources build an RiRequest and Submit() it; the frontend checks it, updates
// its state and delivers it to the target.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "renderer/ri/requests.h"
#include "renderer/ri/target.h"

namespace shl::ri {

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
  // Limits that keep hostile input bounded.
  int maxArchiveDepth = 32;
  int maxBlockDepth = 10000;
  size_t maxFileBytes = size_t(1) << 34;            // per file, after gunzip
  // Inline archive replays in total, counted as requests plus values.
  size_t maxReplayedValues = size_t(1) << 32;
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
  // Comments gathered by a lexer: delivered as ArchiveRecord if kept.
  void Comment(bool structural, std::string_view text, const SourceLocation& where);

  // Parses a RIB file / buffer into this frontend (what ReadArchive does).
  void ParseFile(const std::string& path, const SourceLocation& from);
  void ParseBuffer(std::string_view bytes, const std::string& name);
  // At the end of input: reports blocks left open.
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
    size_t cost = 0;  // requests plus values: what one replay delivers
  };
  // Shared so a replay keeps its body alive while the archive is redefined.
  std::map<std::string, std::shared_ptr<const ArchiveBody>> inlineArchives_;
  std::shared_ptr<ArchiveBody> recording_;  // inside ArchiveBegin while expanding
  std::string recordingName_;
  int recordDepth_ = 0;
  size_t replayed_ = 0;
  // Inside MotionBegin: the times given, the request being moved, how many.
  size_t motionTimes_ = 0, motionCount_ = 0;
  RequestId motionRequest_ = RequestId::Count;
  int errors_ = 0;
  bool aborted_ = false;
  Status first_;
};

}  // namespace shl::ri
