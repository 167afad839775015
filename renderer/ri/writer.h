// A target that writes canonical RIB: one request per line, indented by block
// depth, numbers in their shortest round-trip form, every parameter value in
// brackets. Parsing the output and writing it again gives the same bytes.
// Binary output uses the RISpec 3.2 appendix C encoding (requests defined on
// first use, IEEE floats, float arrays); gzip output is a gzip stream of
// either. Files are written atomically (temporary + rename on Close()).
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "renderer/ri/target.h"
#include "util/error.h"

namespace shl::ri {

struct WriterOptions {
  bool binary = false;
  bool gzip = false;
  bool indent = true;  // two spaces per open block (ASCII only)
};

class RibWriter : public GenericTarget {
 public:
  // Writes into *out (appending); Close() finishes a gzip stream.
  explicit RibWriter(std::string* out, WriterOptions options = {});
  ~RibWriter() override;
  // Writes to path atomically; "-" is stdout.
  static Expected<std::unique_ptr<RibWriter>> Open(const std::string& path, WriterOptions options = {});

  void Request(const RiRequest& r) override;
  // Flushes and commits the file; the first write error if any.
  Status Close();

 private:
  struct Sink;
  RibWriter(std::unique_ptr<Sink> sink, WriterOptions options);
  void Word(std::string_view request);
  void Number(float f);
  void Integer(int i);
  void String(std::string_view s);
  void Floats(const std::vector<float>& v);
  void Ints(const std::vector<int>& v);
  void Strings(const std::vector<std::string>& v);
  void Sep();
  void Indent();
  void EndLine();
  void MaybeFlush();

  std::unique_ptr<Sink> sink_;
  WriterOptions options_;
  std::string buf_;
  int depth_ = 0;
  bool lineStart_ = true;
  int requestCodes_ = 0;
  std::string requestCode_[256];  // binary: names of defined request codes
};

// s as an ASCII RIB string: in double quotes, with \" \\ \n \t \r and
// octal escapes, as RibWriter writes strings.
std::string QuotedRibString(std::string_view s);

}  // namespace shl::ri
