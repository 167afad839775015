#include "raytrace/objcheck.h"

#include <charconv>
#include <cmath>

#include "util/filecheck.h"

namespace shl {

namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// The next whitespace-separated token of a line from pos, up to a '#'
// comment; empty at the end.
std::string_view NextToken(std::string_view line, size_t& pos) {
  while (pos < line.size() && IsBlank(line[pos])) ++pos;
  if (pos == line.size() || line[pos] == '#') return {};
  const size_t b = pos;
  while (pos < line.size() && !IsBlank(line[pos])) ++pos;
  return line.substr(b, pos - b);
}

struct Kind {
  const char* keyword;
  const char* what;     // for messages
  size_t minimum;       // coordinates a line must have
};
constexpr Kind kKinds[] = {{"v", "vertex", 3}, {"vn", "normal", 3}, {"vt", "texture coordinate", 1}};

Status CheckLine(std::string_view line, const std::string& path, int lineNo) {
  size_t pos = 0;
  const std::string_view keyword = NextToken(line, pos);
  if (keyword.empty() || keyword[0] != 'v') return {};  // the common case: faces, groups
  const Kind* kind = nullptr;
  for (const Kind& k : kKinds)
    if (keyword == k.keyword) kind = &k;
  if (!kind) return {};
  const SourceLocation where{path, lineNo, 0};
  size_t count = 0;
  for (std::string_view token = NextToken(line, pos); !token.empty(); token = NextToken(line, pos), ++count) {
    std::string_view digits = token;
    if (digits.size() > 1 && digits[0] == '+') digits.remove_prefix(1);  // from_chars takes no '+'
    double v = 0;
    auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (ec == std::errc::result_out_of_range)  // beyond even double: 1e400
      return MakeError(where, std::string(kind->what) + " coordinate " + PrintableText(token) +
                                  " is beyond the float range");
    if (ec != std::errc() || ptr != digits.data() + digits.size())
      return MakeError(where, "'" + PrintableText(token) + "' is not a number");
    if (!std::isfinite(v)) return MakeError(where, std::string(kind->what) + " is not finite");
    if (!std::isfinite(float(v)))
      return MakeError(where, std::string(kind->what) + " coordinate " + PrintableText(token) +
                                  " is beyond the float range");
  }
  if (count < kind->minimum)
    return MakeError(where, std::string(kind->what) + " needs " + std::to_string(kind->minimum) +
                                (kind->minimum == 1 ? " coordinate" : " coordinates"));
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
