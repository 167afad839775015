#include "util/error.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>

namespace shl {

std::string_view SeverityName(Severity s) {
  switch (s) {
    case Severity::Info: return "info";
    case Severity::Warning: return "warning";
    case Severity::Error: return "error";
    case Severity::Severe: return "severe error";
  }
  return "error";
}

std::string SourceLocation::ToString() const {
  std::string s = file;
  if (line > 0) {
    s += (s.empty() ? "line " : ":") + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
  } else if (byteOffset >= 0) {
    s += (s.empty() ? "byte " : ": byte ") + std::to_string(byteOffset);
  }
  return s;
}

std::string Diagnostic::ToString() const {
  std::string s;
  if (where.Known()) s = where.ToString() + ": ";
  s += SeverityName(severity);
  s += ": ";
  s += message;
  return s;
}

namespace {

class StderrHandler final : public ErrorHandler {
 public:
  void Report(const Diagnostic& d) override {
    std::lock_guard<std::mutex> lock(mutex_);
    std::fprintf(stderr, "%s\n", d.ToString().c_str());
  }

 private:
  std::mutex mutex_;
};

StderrHandler& DefaultHandler() {
  static StderrHandler handler;
  return handler;
}

std::atomic<ErrorHandler*> currentHandler{nullptr};

}  // namespace

ErrorHandler* GetErrorHandler() {
  ErrorHandler* h = currentHandler.load();
  return h ? h : &DefaultHandler();
}

ErrorHandler* SetErrorHandler(ErrorHandler* handler) {
  ErrorHandler* previous = currentHandler.exchange(handler);
  return previous;
}

void Report(Severity s, SourceLocation where, std::string message) {
  GetErrorHandler()->Report(Diagnostic{s, std::move(where), std::move(message)});
}

const std::string& Status::message() const {
  static const std::string empty;
  return error_ ? error_->message : empty;
}

std::string OneLine(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

Error MakeError(const SourceLocation& where, std::string what) {
  if (!where.Known()) return Error{std::move(what)};
  return Error{where.ToString() + ": " + what};
}

void CheckFailed(const char* file, int line, const char* expr, const std::string& msg) {
  std::fprintf(stderr, "%s:%d: CHECK failed: %s%s%s\n", file, line, expr, msg.empty() ? "" : ": ",
               msg.c_str());
  std::abort();
}

}  // namespace shl
