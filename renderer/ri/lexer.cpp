#include "renderer/ri/lexer.h"

#include <algorithm>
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

// After a number: whitespace, a delimiter or binary data.
inline bool IsDelimiterByte(unsigned char c) {
  return (kChars.c[c] & kSpace) || c == '[' || c == ']' || c == '"' || c == '#' || c >= 0x80;
}

enum class NumberText { Ok, Malformed, OutOfRange };

// The decimal exponent of the leading significant digit of a number's text
// ("123" 2, "0.05" -2, "1e400" 400): tells overflow from underflow when
// from_chars says a number is out of range.
long LeadingExponent(const char* s, const char* t) {
  if (s < t && (*s == '+' || *s == '-')) ++s;
  long intDigits = 0, fractionZeros = 0;
  bool point = false, significant = false;
  for (; s < t && ((*s >= '0' && *s <= '9') || *s == '.'); ++s) {
    if (*s == '.') {
      point = true;
    } else if (!significant && *s == '0') {
      if (point) ++fractionZeros;
    } else {
      significant = true;
      if (!point) ++intDigits;
    }
  }
  long exponent = 0;
  if (s < t && (*s == 'e' || *s == 'E')) {
    ++s;
    bool negative = s < t && *s == '-';
    if (s < t && (*s == '+' || *s == '-')) ++s;
    if (std::from_chars(s, t, exponent).ec != std::errc()) exponent = 1L << 40;  // absurdly many digits
    // Far beyond any float, and small enough that adding the digit count
    // below cannot overflow.
    exponent = std::min(exponent, 1L << 40);
    if (negative) exponent = -exponent;
  }
  return (intDigits > 0 ? intDigits - 1 : -(fractionZeros + 1)) + exponent;
}

// Parses [s, t) as a float; too small for a float is 0 (or a denormal),
// too large is OutOfRange.
inline NumberText ParseFloatText(const char* s, const char* t, float* value) {
  if (s < t && *s == '+') ++s;
  auto [end, ec] = std::from_chars(s, t, *value);
  if (end != t) return NumberText::Malformed;
  if (ec == std::errc()) return std::isinf(*value) ? NumberText::OutOfRange : NumberText::Ok;
  if (ec != std::errc::result_out_of_range) return NumberText::Malformed;
  if (LeadingExponent(s, t) >= 0) return NumberText::OutOfRange;
  double d = 0;
  std::from_chars(s, t, d);  // a denormal float may still be a normal double
  *value = *s == '-' ? -std::abs(float(d)) : std::abs(float(d));
  return NumberText::Ok;
}

// Parses [b, e) as a RIB number. isInt tells whether it was written as an
// integer (one that fits an RtInt); other numbers must fit a float.
inline NumberText ParseNumber(const unsigned char* b, const unsigned char* e, double* value, bool* isInt) {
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
    return NumberText::Ok;
  }
  *isInt = false;
  float f;
  NumberText r = ParseFloatText(s, t, &f);
  *value = f;
  return r;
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
      mark_(p_),
      file_(std::move(file)),
      requestTable_(256) {}

Lexer::Lexer(std::unique_ptr<ByteSource> source, std::string file, size_t maxBytes, size_t chunkBytes)
    : p_(nullptr),
      begin_(nullptr),
      end_(nullptr),
      mark_(nullptr),
      source_(std::move(source)),
      maxBytes_(maxBytes),
      chunkBytes_(std::max<size_t>(chunkBytes, 1)),
      file_(std::move(file)),
      requestTable_(256) {}

bool Lexer::Fill() {
  if (!source_ || sourceEnded_) return false;
  size_t keep = size_t(end_ - mark_), pAt = size_t(p_ - mark_);
  base_ += size_t(mark_ - begin_);
  if (keep && mark_ != reinterpret_cast<const unsigned char*>(window_.data()))
    std::memmove(window_.data(), mark_, keep);
  // Read a chunk, or as much again as is kept (a long token) so that
  // growing a window for one token costs amortised linear time. Never all
  // the bytes a binary length asks for in one go: the window grows with
  // the bytes that are there, not with what a hostile length claims.
  size_t want = std::max(chunkBytes_, keep);
  if (window_.size() < keep + want) window_.resize(keep + want);
  size_t got = source_->Read(window_.data() + keep, want);
  if (base_ + keep + got > maxBytes_) {
    got = maxBytes_ > base_ + keep ? maxBytes_ - base_ - keep : 0;
    failure_ = "input exceeds " + std::to_string(maxBytes_) + " bytes";
    sourceEnded_ = true;
  } else if (got < want) {
    failure_ = source_->error();
    sourceEnded_ = true;
  }
  begin_ = mark_ = reinterpret_cast<const unsigned char*>(window_.data());
  p_ = begin_ + pAt;
  end_ = begin_ + keep + got;
  return got > 0;
}

bool Lexer::AtDelimiter() { return !More() || IsDelimiterByte(*p_); }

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
  t.column = int(at - lineStart_) + 1;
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
  for (;;) {
    if (p_ == end_) {
      mark_ = p_;  // nothing to keep
      if (!Fill()) return;
    }
    unsigned char c = *p_;
    if (c == '\n') {
      ++line_;
      lineStart_ = Offset(++p_);
    } else if (kChars.c[c] & kSpace) {
      ++p_;
    } else if (c == '#') {
      LexComment();
    } else {
      return;
    }
  }
}

void Lexer::LexComment() {
  mark_ = ++p_;
  while (More() && *p_ != '\n') ++p_;
  const unsigned char* b = mark_;
  const unsigned char* e = p_;
  bool structural = b < e && *b == '#';
  if (structural) ++b;
  if (e > b && e[-1] == '\r') --e;
  comments_.push_back({structural, std::string(reinterpret_cast<const char*>(b), e - b), line_});
}

Token Lexer::Next() {
  if (hasPushed_) {
    hasPushed_ = false;
    return pushed_;
  }
  for (;;) {
    SkipSpace();
    if (p_ >= end_) return Start(TokenKind::End, Offset(p_));
    unsigned char c = *p_;
    size_t at = Offset(p_);
    mark_ = p_;
    if (c >= 0x80) {
      // Binary definitions (0314, 0315, 0316) produce no token: lex on.
      Token t = LexBinary();
      if (t.kind == TokenKind::End) continue;
      return t;
    }
    if (kChars.c[c] & kNumStart) return LexNumber();
    if (kChars.c[c] & kIdStart) {
      while (More() && (kChars.c[*p_] & kIdChar)) ++p_;
      Token t = Start(TokenKind::Request, at);
      t.text = std::string_view(reinterpret_cast<const char*>(mark_), p_ - mark_);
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
  Token t = Start(TokenKind::Float, Offset(p_));
  mark_ = p_;
  while (More() && (kChars.c[*p_] & kNumChar)) ++p_;
  bool isInt = false;
  bool delimited = AtDelimiter();
  NumberText r = ParseNumber(mark_, p_, &t.number, &isInt);
  if (r == NumberText::Malformed || !delimited) {
    while (!AtDelimiter()) ++p_;
    return MakeError(t, "malformed number '" + std::string(reinterpret_cast<const char*>(mark_), p_ - mark_) + "'");
  }
  if (r == NumberText::OutOfRange)
    return MakeError(t, "number " + std::string(reinterpret_cast<const char*>(mark_), p_ - mark_) +
                            " is outside the range of a float");
  if (isInt) t.kind = TokenKind::Int;
  return t;
}

Token Lexer::LexString() {
  Token t = Start(TokenKind::String, Offset(p_));
  mark_ = ++p_;
  // Fast path: no escapes, no newlines.
  while (More() && *p_ != '"' && *p_ != '\\' && *p_ != '\n') ++p_;
  if (p_ < end_ && *p_ == '"') {
    t.text = std::string_view(reinterpret_cast<const char*>(mark_), p_ - mark_);
    ++p_;
    return t;
  }
  scratch_.assign(reinterpret_cast<const char*>(mark_), p_ - mark_);
  // From here on every byte is copied to scratch_: the window keeps none.
  auto more = [&] {
    mark_ = p_;
    return More();
  };
  while (more() && *p_ != '"') {
    unsigned char c = *p_++;
    if (c == '\n') {
      ++line_;
      lineStart_ = Offset(p_);
      scratch_ += '\n';
      continue;
    }
    if (c != '\\') {
      scratch_ += char(c);
      continue;
    }
    if (!more()) break;
    c = *p_++;
    switch (c) {
      case 'n': scratch_ += '\n'; break;
      case 'r': scratch_ += '\r'; break;
      case 't': scratch_ += '\t'; break;
      case 'b': scratch_ += '\b'; break;
      case 'f': scratch_ += '\f'; break;
      case '\r':  // backslash-newline: line continuation inside a string
        if (more() && *p_ == '\n') ++p_;
        ++line_;
        lineStart_ = Offset(p_);
        break;
      case '\n':
        ++line_;
        lineStart_ = Offset(p_);
        break;
      default:
        if (c >= '0' && c <= '7') {
          int v = c - '0';
          for (int k = 0; k < 2 && more() && *p_ >= '0' && *p_ <= '7'; ++k) v = v * 8 + (*p_++ - '0');
          scratch_ += char(v & 0xff);
        } else {
          scratch_ += char(c);  // \\ \" \' and unknown escapes: the character itself
        }
    }
  }
  if (!more()) return MakeError(t, "unterminated string");
  ++p_;
  t.text = scratch_;
  return t;
}

bool Lexer::ReadUnsigned(int bytes, uint64_t* v) {
  if (!Ensure(size_t(bytes))) return false;
  uint64_t x = 0;
  for (int i = 0; i < bytes; ++i) x = (x << 8) | *p_++;
  *v = x;
  return true;
}

// 0310 + w: n big-endian IEEE floats, decoded as they are read so that a
// hostile n costs no more memory than the bytes that are there.
Token Lexer::LexFloatArray(Token t, uint64_t n) {
  floatArray_.clear();
  for (uint64_t i = 0; i < n;) {
    mark_ = p_;  // decoded bytes need not be kept
    if (!Ensure(4)) return MakeError(t, "truncated binary token");
    uint64_t ready = std::min<uint64_t>(n - i, uint64_t(end_ - p_) / 4);
    for (uint64_t k = 0; k < ready; ++k, ++i) {
      uint32_t u = (uint32_t(p_[0]) << 24) | (uint32_t(p_[1]) << 16) | (uint32_t(p_[2]) << 8) | p_[3];
      float f;
      std::memcpy(&f, &u, 4);
      if (!std::isfinite(f)) {
        t.offset = Offset(p_);
        return MakeError(t, "binary float array: value " + std::to_string(i) + " is " + (std::isnan(f) ? "nan" : "infinite"));
      }
      floatArray_.push_back(f);
      p_ += 4;
    }
  }
  t.kind = TokenKind::FloatArray;
  return t;
}

Token Lexer::LexBinary() {
  Token t = Start(TokenKind::Int, Offset(p_));
  t.binary = true;
  unsigned char code = *p_++;
  auto binaryError = [&](std::string m) { return MakeError(t, std::move(m)); };
  auto truncated = [&] { return binaryError("truncated binary token"); };
  auto readString = [&](uint64_t len) -> bool {
    mark_ = p_;
    if (!Ensure(len)) return false;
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
    if (std::isnan(t.number)) return binaryError("binary float is nan");
    if (std::isinf(float(t.number)))
      return binaryError(std::isinf(t.number) ? "binary float is infinite" : "binary double is outside the range of a float");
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
    return LexFloatArray(t, n);
  }
  if (code == 0xcc || code == 0xcd || code == 0xce) {
    // 0314: define request code; 0315 + w: define string token with (w+1)-byte index.
    uint64_t index;
    if (!ReadUnsigned(code == 0xcc ? 1 : code - 0xcd + 1, &index)) return truncated();
    SkipSpace();
    if (!More()) return truncated();
    Token s;
    if (*p_ == '"') {
      s = LexString();
    } else if (*p_ >= 0x90 && *p_ <= 0xa3) {
      mark_ = p_;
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
    return Start(TokenKind::End, t.offset);  // Next() lexes on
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

// The fast loop shared by ReadFloats and ReadInts: convert(b, e) parses one
// number token [b, e) and returns false to stop before it (Next() then
// lexes it again and reports what is wrong).
template <typename Convert>
bool Lexer::ReadNumbers(Convert&& convert) {
  for (;;) {
    // Inline whitespace skip for the common case; comments and newlines via SkipSpace.
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t')) ++p_;
    if (p_ == end_) {
      mark_ = p_;
      if (!Fill()) return false;
      continue;
    }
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
    mark_ = p_;
    while (More() && (kChars.c[*p_] & kNumChar)) ++p_;
    if (!AtDelimiter() || !convert(mark_, p_)) {
      p_ = mark_;
      return false;
    }
  }
}

bool Lexer::ReadFloats(std::vector<float>& out) {
  return ReadNumbers([&](const unsigned char* b, const unsigned char* e) {
    float v;
    if (ParseFloatText(reinterpret_cast<const char*>(b), reinterpret_cast<const char*>(e), &v) != NumberText::Ok)
      return false;
    out.push_back(v);
    return true;
  });
}

bool Lexer::ReadInts(std::vector<int>& out, bool* badNumber) {
  *badNumber = false;
  return ReadNumbers([&](const unsigned char* b, const unsigned char* e) {
    double v;
    bool isInt;
    if (ParseNumber(b, e, &v, &isInt) != NumberText::Ok) return false;
    // Integral floats ("[4.0 4.0]", as other renderers' exporters write
    // integer arrays) are integers; "4.5" is not.
    if (!isInt && (v != std::floor(v) || std::abs(v) >= 2147483648.0)) return *badNumber = true, false;
    out.push_back(int(v));
    return true;
  });
}

}  // namespace shl::ri
