// RIB tokens from a byte buffer or a ByteSource read in chunks: ASCII RIB
// (RISpec 3.2 appendix C.1) and the binary encoding (appendix C.2), which
// may be mixed freely in one stream. Comments are not tokens: they are
// collected in Comments() so the parser can pass them on after the request
// they appear in.
//
// Numbers are RtFloat / RtInt: a number outside float range (ASCII 1e39,
// a binary double of 1e39) and a binary float that is inf or nan are
// errors, as a renderer cannot use them; a number too small for a float
// reads as 0 (or the nearest denormal).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "renderer/ri/source.h"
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
  // The whole input in memory (not copied: it must outlive the lexer).
  Lexer(std::string_view data, std::string file);
  // Input read from source in chunks as the lexer consumes it: memory holds
  // one chunk plus the token being lexed. More than maxBytes of input is an
  // error, as is a failure of the source: the input then ends early, and
  // TakeFailure() says why. chunkBytes is how much is read at a time (tests
  // use a few bytes to put chunk boundaries inside every kind of token).
  Lexer(std::unique_ptr<ByteSource> source, std::string file, size_t maxBytes, size_t chunkBytes = size_t(1) << 20);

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

  // Binary float arrays decoded by the last FloatArray token (all finite).
  const std::vector<float>& FloatArrayValues() const { return floatArray_; }

  // Why the input ended before its end (read error, corrupt or truncated
  // gzip, maxBytes exceeded), once; empty if it did not.
  std::string TakeFailure() { return std::exchange(failure_, {}); }

  std::vector<Comment>& Comments() { return comments_; }
  SourceLocation Where(const Token& t) const;
  const std::string& File() const { return file_; }

 private:
  void SkipSpace();
  void LexComment();
  Token MakeError(const Token& start, std::string message);
  Token LexNumber();
  Token LexString();
  Token LexBinary();
  Token LexFloatArray(Token t, uint64_t n);
  bool ReadUnsigned(int bytes, uint64_t* v);
  Token Start(TokenKind k, size_t at);
  template <typename Convert>
  bool ReadNumbers(Convert&& convert);

  // Stream offset of a position in the window.
  size_t Offset(const unsigned char* p) const { return base_ + size_t(p - begin_); }
  // True if a byte is at p_, reading more input if needed.
  bool More() { return p_ < end_ || Fill(); }
  // At least n bytes from p_ on (false if the input ends first).
  bool Ensure(size_t n) {
    while (size_t(end_ - p_) < n)
      if (!Fill()) return false;
    return true;
  }
  bool AtDelimiter();
  // Reads more input into the window, keeping [mark_, end_): the token
  // being lexed. Moves p_, mark_ and end_ with the bytes. False at the end.
  bool Fill();

  // The window [begin_, end_) of the input; p_ is the next byte, mark_ the
  // first byte a refill must keep. In memory mode the window is the input.
  const unsigned char* p_;
  const unsigned char* begin_;
  const unsigned char* end_;
  const unsigned char* mark_;
  size_t base_ = 0;  // stream offset of begin_
  std::unique_ptr<ByteSource> source_;  // null in memory mode
  std::string window_;
  size_t maxBytes_ = 0, chunkBytes_ = 0;
  bool sourceEnded_ = false;
  std::string failure_;  // why the input stopped early, until taken
  std::string file_;
  int line_ = 1;
  size_t lineStart_ = 0;  // stream offset of the current line
  std::string scratch_, message_;
  std::vector<float> floatArray_;
  std::vector<std::string> stringTable_;   // binary: defined strings
  std::vector<std::string> requestTable_;  // binary: defined request codes (256)
  std::vector<Comment> comments_;
  Token pushed_;
  bool hasPushed_ = false;
};

}  // namespace shl::ri
