// Shared by the ri tests: a target that records requests and an error
// handler that collects diagnostics.
#pragma once

#include <string>
#include <vector>

#include "renderer/ri/target.h"
#include "util/error.h"

namespace shl::ri::test {

class Recorder : public GenericTarget {
 public:
  void Request(const RiRequest& r) override {
    requests.push_back(r);
    where.push_back(Where());
  }
  std::vector<RequestId> Ids() const {
    std::vector<RequestId> ids;
    for (auto& r : requests) ids.push_back(r.id);
    return ids;
  }
  std::vector<RiRequest> requests;
  std::vector<SourceLocation> where;
};

class Diagnostics : public ErrorHandler {
 public:
  Diagnostics() : scope_(this) {}
  void Report(const Diagnostic& d) override { messages.push_back(d.ToString()); }
  std::vector<std::string> messages;

 private:
  ScopedErrorHandler scope_;
};

}  // namespace shl::ri::test
