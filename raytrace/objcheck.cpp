#include "raytrace/objcheck.h"

#include <charconv>
#include <cmath>
#include <vector>

namespace shl {

namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// The whitespace-separated tokens of one line, up to a '#' comment.
std::vector<std::string_view> Tokens(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  for (;;) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    if (i == line.size() || line[i] == '#') return out;
    const size_t b = i;
    while (i < line.size() && !IsBlank(line[i])) ++i;
    out.push_back(line.substr(b, i - b));
  }
}

struct Kind {
  const char* keyword;
  const char* what;     // for messages
  size_t minimum;       // coordinates a line must have
};
constexpr Kind kKinds[] = {{"v", "vertex", 3}, {"vn", "normal", 3}, {"vt", "texture coordinate", 1}};

Status CheckLine(std::string_view line, const std::string& path, int lineNo) {
  const std::vector<std::string_view> t = Tokens(line);
  if (t.empty()) return {};
  const Kind* kind = nullptr;
  for (const Kind& k : kKinds)
    if (t[0] == k.keyword) kind = &k;
  if (!kind) return {};
  const SourceLocation where{path, lineNo, 0};
  if (t.size() - 1 < kind->minimum)
    return MakeError(where, std::string(kind->what) + " needs " + std::to_string(kind->minimum) +
                                (kind->minimum == 1 ? " coordinate" : " coordinates"));
  for (size_t k = 1; k < t.size(); ++k) {
    std::string_view tok = t[k];
    if (tok.size() > 1 && tok[0] == '+') tok.remove_prefix(1);  // from_chars takes no '+'
    double v = 0;
    auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (ec == std::errc::result_out_of_range)  // beyond even double: 1e400
      return MakeError(where, std::string(kind->what) + " coordinate " + std::string(t[k]) +
                                  " is beyond the float range");
    if (ec != std::errc() || ptr != tok.data() + tok.size())
      return MakeError(where, "'" + std::string(t[k]) + "' is not a number");
    if (!std::isfinite(v)) return MakeError(where, std::string(kind->what) + " is not finite");
    if (!std::isfinite(float(v)))
      return MakeError(where, std::string(kind->what) + " coordinate " + std::string(t[k]) +
                                  " is beyond the float range");
  }
  return {};
}

}  // namespace

Status CheckObjNumbers(std::string_view bytes, const std::string& path) {
  // Lines end in \n, \r\n or a lone \r, as tinyobjloader reads them.
  int lineNo = 0;
  size_t pos = 0;
  while (pos < bytes.size()) {
    size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n' && bytes[end] != '\r') ++end;
    ++lineNo;
    if (Status s = CheckLine(bytes.substr(pos, end - pos), path, lineNo); !s) return s;
    if (end < bytes.size() && bytes[end] == '\r' && end + 1 < bytes.size() && bytes[end + 1] == '\n') ++end;
    pos = end + 1;
  }
  return {};
}

}  // namespace shl
