#include "renderer/ri/lexer.h"

#include <charconv>
#include <cmath>
#include <cstring>

namespace shl::ri {

namespace {

// Character classes of ASCII RIB.
enum : unsigned char { kOther = 0, kSpace = 1, kNumStart = 2, kIdStart = 4, kIdChar = 8, kNumChar = 16 };

struct CharTable {
  unsigned char c[256] = {};
  constexpr CharTable() {
    c[int(' ')] = c[int('\t')] = c[int('\r')] = c[int('\n')] = c[int('\f')] = c[int('\v')] = kSpace;
    for (int i = '0'; i <= '9'; ++i) c[i] = kNumStart | kIdChar | kNumChar;
    c[int('-')] = c[int('+')] = kNumStart | kNumChar;
    c[int('.')] = kNumStart | kNumChar;
    for (int i = 'a'; i <= 'z'; ++i) c[i] = kIdStart | kIdChar;
    for (int i = 'A'; i <= 'Z'; ++i) c[i] = kIdStart | kIdChar;
    c[int('_')] = kIdStart | kIdChar;
    c[int('e')] |= kNumChar;
    c[int('E')] |= kNumChar;
  }
};
constexpr CharTable kChars;

// After a number: whitespace, a delimiter, binary data or the end.
inline bool IsDelimiter(const unsigned char* p, const unsigned char* end) {
  if (p == end) return true;
  unsigned char c = *p;
  return (kChars.c[c] & kSpace) || c == '[' || c == ']' || c == '"' || c == '#' || c >= 0x80;
}

inline const unsigned char* ScanNumber(const unsigned char* p, const unsigned char* end) {
  while (p < end && (kChars.c[*p] & kNumChar)) ++p;
  return p;
}

// Parses [b, e) as a RIB number. isInt tells whether it was written as an
// integer. Returns false if the text is not a number.
inline bool ParseNumber(const unsigned char* b, const unsigned char* e, double* value, bool* isInt) {
  const char* s = reinterpret_cast<const char*>(b);
  const char* t = reinterpret_cast<const char*>(e);
  bool neg = false;
  const char* d = s;
  if (d < t && (*d == '+' || *d == '-')) neg = *d++ == '-';
  const char* q = d;
  int64_t iv = 0;
  while (q < t && *q >= '0' && *q <= '9' && q - d < 18) iv = iv * 10 + (*q++ - '0');
  if (q == t && q > d) {
    *value = double(neg ? -iv : iv);
    *isInt = std::abs(*value) <= 2147483647.0;
    return true;
  }
  *isInt = false;
  if (*s == '+') ++s;
  auto [end, ec] = std::from_chars(s, t, *value);
  return end == t && (ec == std::errc() || ec == std::errc::result_out_of_range);
}

inline bool ParseFloat(const unsigned char* b, const unsigned char* e, float* value) {
  const char* s = reinterpret_cast<const char*>(b);
  const char* t = reinterpret_cast<const char*>(e);
  if (s < t && *s == '+') ++s;
  auto [end, ec] = std::from_chars(s, t, *value);
  return end == t && (ec == std::errc() || ec == std::errc::result_out_of_range);
}

}  // namespace

std::string_view TokenKindName(TokenKind k) {
  switch (k) {
    case TokenKind::End: return "end of file";
    case TokenKind::Request: return "request";
    case TokenKind::Int: return "integer";
    case TokenKind::Float: return "float";
    case TokenKind::String: return "string";
    case TokenKind::ArrayBegin: return "'['";
    case TokenKind::ArrayEnd: return "']'";
    case TokenKind::FloatArray: return "float array";
    case TokenKind::Error: return "error";
  }
  return "?";
}

Lexer::Lexer(std::string_view data, std::string file)
    : p_(reinterpret_cast<const unsigned char*>(data.data())),
      begin_(p_),
      end_(p_ + data.size()),
      file_(std::move(file)),
      lineStart_(p_),
      requestTable_(256) {}

SourceLocation Lexer::Where(const Token& t) const {
  SourceLocation w;
  w.file = file_;
  if (t.binary) {
    w.byteOffset = int64_t(t.offset);
  } else {
    w.line = t.line;
    w.column = t.column;
  }
  return w;
}

Token Lexer::Start(TokenKind k, size_t at) {
  Token t;
  t.kind = k;
  t.offset = at;
  t.line = line_;
  t.column = int(begin_ + at - lineStart_) + 1;
  return t;
}

Token Lexer::MakeError(const Token& start, std::string message) {
  Token t = start;
  t.kind = TokenKind::Error;
  message_ = std::move(message);
  t.text = message_;
  return t;
}

void Lexer::SkipSpace() {
  while (p_ < end_) {
    unsigned char c = *p_;
    if (c == '\n') {
      ++line_;
      lineStart_ = ++p_;
    } else if (kChars.c[c] & kSpace) {
      ++p_;
    } else if (c == '#') {
      const unsigned char* b = ++p_;
      bool structural = p_ < end_ && *p_ == '#';
      if (structural) b = ++p_;
      while (p_ < end_ && *p_ != '\n') ++p_;
      const unsigned char* e = p_;
      if (e > b && e[-1] == '\r') --e;
      comments_.push_back({structural, std::string(reinterpret_cast<const char*>(b), e - b), line_});
    } else {
      return;
    }
  }
}

Token Lexer::Next() {
  if (hasPushed_) {
    hasPushed_ = false;
    return pushed_;
  }
  for (;;) {
    SkipSpace();
    if (p_ >= end_) return Start(TokenKind::End, size_t(p_ - begin_));
    unsigned char c = *p_;
    size_t at = size_t(p_ - begin_);
    if (c >= 0x80) {
      // Binary definitions (0314, 0315, 0316) produce no token: lex on.
      Token t = LexBinary();
      if (t.kind == TokenKind::End && p_ < end_) continue;
      return t;
    }
    if (kChars.c[c] & kNumStart) return LexNumber();
    if (kChars.c[c] & kIdStart) {
      const unsigned char* b = p_;
      while (p_ < end_ && (kChars.c[*p_] & kIdChar)) ++p_;
      Token t = Start(TokenKind::Request, at);
      t.text = std::string_view(reinterpret_cast<const char*>(b), p_ - b);
      return t;
    }
    if (c == '"') return LexString();
    if (c == '[') {
      ++p_;
      return Start(TokenKind::ArrayBegin, at);
    }
    if (c == ']') {
      ++p_;
      return Start(TokenKind::ArrayEnd, at);
    }
    ++p_;
    char buf[64];
    if (c >= 0x20 && c < 0x7f)
      std::snprintf(buf, sizeof buf, "unexpected character '%c'", c);
    else
      std::snprintf(buf, sizeof buf, "unexpected byte 0x%02x", c);
    return MakeError(Start(TokenKind::Error, at), buf);
  }
}

Token Lexer::LexNumber() {
  size_t at = size_t(p_ - begin_);
  const unsigned char* b = p_;
  p_ = ScanNumber(p_, end_);
  Token t = Start(TokenKind::Float, at);
  bool isInt = false;
  if (!ParseNumber(b, p_, &t.number, &isInt) || !IsDelimiter(p_, end_)) {
    while (p_ < end_ && !IsDelimiter(p_, end_)) ++p_;
 return MakeError(t, "malformed number '" + std::string(reinterpret_cast<const char*>(b), p_ - b) + "'");
  }
  if (isInt) t.kind = TokenKind::Int;
  return t;
}

Token Lexer::LexString() {
  size_t at = size_t(p_ - begin_);
  Token t = Start(TokenKind::String, at);
  const unsigned char* b = ++p_;
  // Fast path: no escapes, no newlines.
  while (p_ < end_ && *p_ != '"' && *p_ != '\\' && *p_ != '\n') ++p_;
  if (p_ < end_ && *p_ == '"') {
    t.text = std::string_view(reinterpret_cast<const char*>(b), p_ - b);
    ++p_;
    return t;
  }
  scratch_.assign(reinterpret_cast<const char*>(b), p_ - b);
  while (p_ < end_ && *p_ != '"') {
    unsigned char c = *p_++;
    if (c == '\n') {
      ++line_;
      lineStart_ = p_;
      scratch_ += '\n';
      continue;
    }
    if (c != '\\') {
      scratch_ += char(c);
      continue;
    }
    if (p_ >= end_) break;
    c = *p_++;
    switch (c) {
      case 'n': scratch_ += '\n'; break;
      case 'r': scratch_ += '\r'; break;
      case 't': scratch_ += '\t'; break;
      case 'b': scratch_ += '\b'; break;
      case 'f': scratch_ += '\f'; break;
      case '\r':  // backslash-newline: line continuation inside a string
        if (p_ < end_ && *p_ == '\n') ++p_;
        ++line_;
        lineStart_ = p_;
        break;
      case '\n':
        ++line_;
        lineStart_ = p_;
        break;
      default:
        if (c >= '0' && c <= '7') {
          int v = c - '0';
          for (int k = 0; k < 2 && p_ < end_ && *p_ >= '0' && *p_ <= '7'; ++k) v = v * 8 + (*p_++ - '0');
          scratch_ += char(v & 0xff);
        } else {
          scratch_ += char(c);  // \\ \" \' and unknown escapes: the character itself
        }
    }
  }
  if (p_ >= end_) return MakeError(t, "unterminated string");
  ++p_;
  t.text = scratch_;
  return t;
}

bool Lexer::ReadUnsigned(int bytes, uint64_t* v) {
  if (end_ - p_ < bytes) return false;
  uint64_t x = 0;
  for (int i = 0; i < bytes; ++i) x = (x << 8) | *p_++;
  *v = x;
  return true;
}

Token Lexer::LexBinary() {
  size_t at = size_t(p_ - begin_);
  Token t = Start(TokenKind::Int, at);
  t.binary = true;
  unsigned char code = *p_++;
  auto binaryError = [&](std::string m) { return MakeError(t, std::move(m)); };
  auto truncated = [&] { return binaryError("truncated binary token"); };
  auto readString = [&](uint64_t len) -> bool {
    if (uint64_t(end_ - p_) < len) return false;
    t.kind = TokenKind::String;
    t.text = std::string_view(reinterpret_cast<const char*>(p_), len);
    p_ += len;
    return true;
  };
  if (code <= 0x8f) {
    // 0200 + 4d + w: (w+1)-byte fixed point with d bytes of fraction.
    // Only the 4-byte form is two's complement; shorter forms are unsigned.
    // That is how the one open implementation reads and writes them (Aqsis
    // emits 200 as 0200 0310 and -1 as four bytes), and our writer emits only
    // values both readings agree on (see RibWriter::Integer).
    int w = code & 3, d = (code >> 2) & 3;
    uint64_t u;
    if (!ReadUnsigned(w + 1, &u)) return truncated();
    int64_t s = w == 3 ? int64_t(int32_t(uint32_t(u))) : int64_t(u);
    t.number = std::ldexp(double(s), -8 * d);
    t.kind = d == 0 ? TokenKind::Int : TokenKind::Float;
    return t;
  }
  if (code <= 0x9f) {  // 0220 + l: short string
    if (!readString(code - 0x90)) return truncated();
    return t;
  }
  if (code <= 0xa3) {  // 0240 + w: string with (w+1)-byte length
    uint64_t len;
    if (!ReadUnsigned(code - 0xa0 + 1, &len) || !readString(len)) return truncated();
    return t;
  }
  if (code == 0xa4 || code == 0xa5) {  // IEEE float / double, big-endian
    uint64_t u;
    if (!ReadUnsigned(code == 0xa4 ? 4 : 8, &u)) return truncated();
    if (code == 0xa4) {
      uint32_t u32 = uint32_t(u);
      float f;
      std::memcpy(&f, &u32, 4);
      t.number = f;
    } else {
      double d;
      std::memcpy(&d, &u, 8);
      t.number = d;
    }
    t.kind = TokenKind::Float;
    return t;
  }
  if (code == 0xa6) {  // encoded request
    uint64_t c;
    if (!ReadUnsigned(1, &c)) return truncated();
    if (requestTable_[c].empty()) return binaryError("undefined binary request code " + std::to_string(c));
    t.kind = TokenKind::Request;
    t.text = requestTable_[c];
    return t;
  }
  if (code >= 0xc8 && code <= 0xcb) {  // 0310 + w: float array with (w+1)-byte length
    uint64_t n;
    if (!ReadUnsigned(code - 0xc8 + 1, &n)) return truncated();
    if (uint64_t(end_ - p_) / 4 < n) return truncated();
    floatArray_.resize(n);
    for (uint64_t i = 0; i < n; ++i) {
      uint32_t u = (uint32_t(p_[0]) << 24) | (uint32_t(p_[1]) << 16) | (uint32_t(p_[2]) << 8) | p_[3];
      std::memcpy(&floatArray_[i], &u, 4);
      p_ += 4;
    }
    t.kind = TokenKind::FloatArray;
    return t;
  }
  if (code == 0xcc || code == 0xcd || code == 0xce) {
    // 0314: define request code; 0315 + w: define string token with (w+1)-byte index.
    uint64_t index;
    if (!ReadUnsigned(code == 0xcc ? 1 : code - 0xcd + 1, &index)) return truncated();
    SkipSpace();
    if (p_ >= end_) return truncated();
    Token s;
    if (*p_ == '"') {
      s = LexString();
    } else if (*p_ >= 0x90 && *p_ <= 0xa3) {
      s = LexBinary();
    } else {
      return binaryError("binary definition without a string");
    }
    if (s.kind != TokenKind::String) return s;
    if (code == 0xcc) {
      requestTable_[index].assign(s.text);
    } else {
      if (index >= stringTable_.size()) stringTable_.resize(index + 1);
      stringTable_[index].assign(s.text);
    }
    Token none = Start(TokenKind::End, at);
    return none;  // Next() lexes on
  }
  if (code == 0xcf || code == 0xd0) {  // 0317 + w: interpolate defined string
    uint64_t index;
    if (!ReadUnsigned(code - 0xcf + 1, &index)) return truncated();
    if (index >= stringTable_.size()) return binaryError("undefined binary string " + std::to_string(index));
    t.kind = TokenKind::String;
    t.text = stringTable_[index];
    return t;
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, "reserved binary code 0%o", unsigned(code));
  return binaryError(buf);
}

// The fast loop shared by ReadFloats and ReadInts: convert(b, e, out) parses
// one number token [b, e) and returns false to stop before it.
template <typename Convert>
bool Lexer::ReadNumbers(Convert&& convert) {
  for (;;) {
    // Inline whitespace skip for the common case; comments and newlines via SkipSpace.
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t')) ++p_;
    if (p_ >= end_) return false;
    unsigned char c = *p_;
    if (c == ']') {
      ++p_;
      return true;
    }
    if (!(kChars.c[c] & kNumStart)) {
      if (kChars.c[c] & kSpace || c == '#') {
        SkipSpace();
        continue;
      }
      return false;
    }
    const unsigned char* e = ScanNumber(p_, end_);
    if (!IsDelimiter(e, end_) || !convert(p_, e)) return false;  // Next() reports it
    p_ = e;
  }
}

bool Lexer::ReadFloats(std::vector<float>& out) {
  return ReadNumbers([&](const unsigned char* b, const unsigned char* e) {
    float v;
    if (!ParseFloat(b, e, &v)) return false;
    out.push_back(v);
    return true;
  });
}

bool Lexer::ReadInts(std::vector<int>& out, bool* badNumber) {
  *badNumber = false;
  return ReadNumbers([&](const unsigned char* b, const unsigned char* e) {
    double v;
    bool isInt;
    if (!ParseNumber(b, e, &v, &isInt)) return false;
    if (!isInt) return *badNumber = true, false;
    out.push_back(int(v));
    return true;
  });
}

}  // namespace shl::ri
