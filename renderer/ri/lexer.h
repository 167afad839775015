// RIB tokens from a byte buffer: ASCII RIB (RISpec 3.2 appendix C.1) and
// the binary encoding (appendix C.2), which may be mixed freely in one
// stream. Comments are not tokens: they are collected in Comments() so the
// parser can pass them on after the request they appear in.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "util/error.h"

namespace shl::ri {

enum class TokenKind { End, Request, Int, Float, String, ArrayBegin, ArrayEnd, FloatArray, Error };
std::string_view TokenKindName(TokenKind k);

struct Token {
  TokenKind kind = TokenKind::End;
  // Request name, string contents or error message. Valid until the next
  // call of Next() (Unget keeps it valid).
  std::string_view text;
  double number = 0;  // Int and Float
  bool binary = false;  // came from the binary encoding: located by byte offset
  size_t offset = 0;
  int line = 0, column = 0;
  bool IsNumber() const { return kind == TokenKind::Int || kind == TokenKind::Float; }
};

struct Comment {
  bool structural;   // "##" comment: RenderMan structure comment
  std::string text;  // after the '#' / "##", without the newline
  int line;
};

class Lexer {
 public:
  Lexer(std::string_view data, std::string file);

  Token Next();
  // Makes the next Next() return t again (one token of push-back).
  void Unget(const Token& t) {
    pushed_ = t;
    hasPushed_ = true;
  }

  // Fast path for numeric arrays after '[': appends numbers to out until a
  // non-number. Returns true if it stopped at (and consumed) ']', false if
  // it stopped at something else (left for Next()). Numbers that are not
  // integers make ReadInts stop with *badNumber set.
  bool ReadFloats(std::vector<float>& out);
  bool ReadInts(std::vector<int>& out, bool* badNumber);

  // Binary float arrays decoded by the last FloatArray token.
  const std::vector<float>& FloatArrayValues() const { return floatArray_; }

  std::vector<Comment>& Comments() { return comments_; }
  SourceLocation Where(const Token& t) const;
  const std::string& File() const { return file_; }

 private:
  void SkipSpace();
  Token MakeError(const Token& start, std::string message);
  Token LexNumber();
  Token LexString();
  Token LexBinary();
  bool ReadUnsigned(int bytes, uint64_t* v);
  Token Start(TokenKind k, size_t at);
  template <typename Convert>
  bool ReadNumbers(Convert&& convert);

  const unsigned char* p_;
  const unsigned char* begin_;
  const unsigned char* end_;
  std::string file_;
  int line_ = 1;
  const unsigned char* lineStart_;
  std::string scratch_, message_;
  std::vector<float> floatArray_;
  std::vector<std::string> stringTable_;   // binary: defined strings
  std::vector<std::string> requestTable_;  // binary: defined request codes (256)
  std::vector<Comment> comments_;
  Token pushed_;
  bool hasPushed_ = false;
};

}  // namespace shl::ri
