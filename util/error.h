// Error reporting for shlight libraries.
//
// User-input problems (a RIB file, a shader, a point cloud) are described by a
// Diagnostic: a severity, where it happened (file:line:col, or file plus a byte
// offset for binary files) and a message. Libraries never print or exit; they
// hand diagnostics to the current ErrorHandler and return a failed Status or
// Expected<T>. Programming errors (broken invariants) use CHECK / DCHECK.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace shl {

enum class Severity { Info, Warning, Error, Severe };
std::string_view SeverityName(Severity s);

// Where a problem happened. line/column are 1-based; 0 means unknown.
// For binary files byteOffset is used instead (-1 means unknown).
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  int64_t byteOffset = -1;

  // "file:line:col", "file:line", "file: byte 123", or "file".
  std::string ToString() const;
  bool Known() const { return !file.empty() || line > 0 || byteOffset >= 0; }
};

struct Diagnostic {
  Severity severity = Severity::Error;
  SourceLocation where;
  std::string message;

  // "file:line:col: error: message" (the location part omitted if unknown).
  std::string ToString() const;
};

// Receives diagnostics. The default handler writes them to stderr, one per
// line; tools install their own (prefixing the tool name), tests install one
// that records.
class ErrorHandler {
 public:
  virtual ~ErrorHandler() = default;
  virtual void Report(const Diagnostic& d) = 0;
};

// Process-wide handler; SetErrorHandler returns the previous one. Passing
// nullptr restores the default stderr handler. Thread safe.
ErrorHandler* GetErrorHandler();
ErrorHandler* SetErrorHandler(ErrorHandler* handler);
void Report(Severity s, SourceLocation where, std::string message);
inline void Warning(SourceLocation where, std::string message) {
  Report(Severity::Warning, std::move(where), std::move(message));
}

// Installs a handler for the lifetime of a scope (tests, tools).
class ScopedErrorHandler {
 public:
  explicit ScopedErrorHandler(ErrorHandler* h) : previous_(SetErrorHandler(h)) {}
  ~ScopedErrorHandler() { SetErrorHandler(previous_); }
  ScopedErrorHandler(const ScopedErrorHandler&) = delete;
  ScopedErrorHandler& operator=(const ScopedErrorHandler&) = delete;

 private:
  ErrorHandler* previous_;
};

// The error carried by a failed Status / Expected: a complete one-line message
// that already names the file and position ("a.ptc: byte 188: unknown type 'foo'").
struct Error {
  std::string message;
};

// Result of an operation that returns nothing. [[nodiscard]] so a failed read
// or write cannot be ignored silently.
class [[nodiscard]] Status {
 public:
  Status() = default;  // success
  Status(Error e) : error_(std::make_shared<Error>(std::move(e))) {}
  static Status Ok() { return {}; }

  bool ok() const { return !error_; }
  explicit operator bool() const { return ok(); }
  const std::string& message() const;

 private:
  std::shared_ptr<Error> error_;
};

// A value or an Error.
template <typename T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : v_(std::move(value)) {}
  Expected(Error e) : v_(std::move(e)) {}
  // A failed Status converts into a failed Expected (for propagation).
  Expected(const Status& s) : v_(Error{s.message()}) {}

  bool has_value() const { return v_.index() == 0; }
  explicit operator bool() const { return has_value(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  const std::string& message() const { return std::get<1>(v_).message; }
  Status status() const { return has_value() ? Status() : Status(std::get<1>(v_)); }

 private:
  std::variant<T, Error> v_;
};

// A library's message (tinyobjloader, OpenImageIO, Ceres) as one line:
// line breaks become spaces, trailing whitespace goes.
std::string OneLine(std::string message);

// Builds an Error whose message is "<where>: <what>".
Error MakeError(const SourceLocation& where, std::string what);
inline Error MakeError(std::string what) { return Error{std::move(what)}; }

// Invariant checks. CHECK is always on; DCHECK only in debug builds.
[[noreturn]] void CheckFailed(const char* file, int line, const char* expr, const std::string& msg);

}  // namespace shl

#define SHL_STR_(x) #x
#define CHECK(cond)                                                   \
  do {                                                                \
    if (!(cond)) ::shl::CheckFailed(__FILE__, __LINE__, #cond, {});   \
  } while (0)
#define CHECK_MSG(cond, msg)                                          \
  do {                                                                \
    if (!(cond)) ::shl::CheckFailed(__FILE__, __LINE__, #cond, (msg)); \
  } while (0)
#ifdef NDEBUG
#define DCHECK(cond) \
  do {               \
  } while (0)
#else
#define DCHECK(cond) CHECK(cond)
#endif
