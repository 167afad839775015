#include "renderer/ri/parser.h"

#include <cmath>
#include <cstdio>

namespace shl::ri {

namespace {

// Thrown inside one request's parsing; caught by the request loop, which
// reports it and resynchronises at the next request name.
struct BadRequest {
  Token at;
  std::string message;
};

// An integer token, or a float token holding an integer ("4.0").
bool IsIntegral(const Token& t) {
  return t.kind == TokenKind::Int ||
         (t.kind == TokenKind::Float && t.number == std::floor(t.number) && std::abs(t.number) < 2147483648.0);
}

std::string Describe(const Token& t) {
  switch (t.kind) {
    case TokenKind::Request: return "request name '" + std::string(t.text) + "'";
    case TokenKind::String: return "string \"" + std::string(t.text.substr(0, 40)) + "\"";
    case TokenKind::Int:
    case TokenKind::Float: {
      char buf[40];
      std::snprintf(buf, sizeof buf, "number %g", t.number);
      return buf;
    }
    default: return std::string(TokenKindName(t.kind));
  }
}

class RequestParser {
 public:
  RequestParser(Lexer& lex, Frontend& fe) : lex_(lex), fe_(fe) {}

  void Run() {
    RiRequest req;
    for (;;) {
      if (fe_.Aborted()) return;
      Token t = lex_.Next();
      // Comments lexed so far came before t (those inside the previous
      // request's arguments follow that request).
      FlushComments();
      if (t.kind == TokenKind::End) {
        // The input may have stopped early: say why, where it stopped.
        if (std::string why = lex_.TakeFailure(); !why.empty()) fe_.Error(lex_.Where(t), {}, why);
        break;
      }
      if (t.kind == TokenKind::Error) {
        fe_.Error(lex_.Where(t), {}, t.text);
        continue;
      }
      if (t.kind != TokenKind::Request) {
        fe_.Error(lex_.Where(t), {}, "expected a request name, found " + Describe(t));
        SkipToRequest();
        continue;
      }
      const RequestInfo* info = FindRequest(t.text);
      if (!info) {
        fe_.Error(lex_.Where(t), {}, "unknown request '" + std::string(t.text) + "'");
        SkipToRequest();
        continue;
      }
      SourceLocation where = lex_.Where(t);
      try {
        ParseArguments(*info, req);
      } catch (const BadRequest& e) {
        // Missing arguments are reported at the request, bad ones where they are.
        bool missing = e.at.kind == TokenKind::End || e.at.kind == TokenKind::Request;
        fe_.Error(missing ? where : lex_.Where(e.at), info->name, e.message);
        if (e.at.kind != TokenKind::Request && e.at.kind != TokenKind::End) SkipToRequest();
        continue;
      }
      fe_.Submit(req, where);
    }
    FlushComments();
  }

 private:
  [[noreturn]] void Fail(const Token& t, std::string message) {
    if (t.kind == TokenKind::Error) message.assign(t.text);  // the lexer's reason
    if (t.kind == TokenKind::Request || t.kind == TokenKind::End) lex_.Unget(t);
    throw BadRequest{t, std::move(message)};
  }

  // The fast integer loop stopped at a number that is not an integer: report it where it is.
  [[noreturn]] void FailNotInteger(const std::string& what) {
    Token n = lex_.Next();
    Fail(n, "expected " + what + ", found " + Describe(n));
  }

  void SkipToRequest() {
    for (;;) {
      Token t = lex_.Next();
      if (t.kind == TokenKind::Request || t.kind == TokenKind::End) {
        lex_.Unget(t);
        return;
      }
    }
  }

  void FlushComments() {
    auto& comments = lex_.Comments();
    if (comments.empty()) return;
    for (const Comment& c : comments) {
      SourceLocation w;
      w.file = lex_.File();
      w.line = c.line;
      fe_.Comment(c.structural, c.text, w);
    }
    comments.clear();
  }

  // One number for a Float/Int argument; bracketed groups ("Color [1 0 0]",
  // "Bound [0 1 0 1 0 1]") are spread over consecutive number arguments.
  double NextNumber(std::string_view what) {
    if (queuePos_ < queue_.size()) return queue_[queuePos_++];
    Token t = lex_.Next();
    if (t.IsNumber()) return t.number;
    if (t.kind == TokenKind::ArrayBegin) {
      queue_.clear();
      queuePos_ = 0;
      if (!lex_.ReadFloats(queue_)) ReadArrayRest(queue_);
      if (queue_.empty()) Fail(t, "empty array where " + std::string(what) + " was expected");
      return queue_[queuePos_++];
    }
    if (t.kind == TokenKind::FloatArray && !lex_.FloatArrayValues().empty()) {
      queue_ = lex_.FloatArrayValues();
      queuePos_ = 0;
      return queue_[queuePos_++];
    }
    Fail(t, "expected " + std::string(what) + ", found " + Describe(t));
  }

  void EndNumberGroup() {
    if (queuePos_ < queue_.size()) {
      Token t;
      t.kind = TokenKind::End;
      throw BadRequest{t, "too many values in array (" + std::to_string(queue_.size()) + ")"};
    }
    queue_.clear();
    queuePos_ = 0;
  }

  // After ReadFloats stopped at something other than ']': binary numbers or
  // float arrays inside brackets, or an error.
  void ReadArrayRest(std::vector<float>& out) {
    for (;;) {
      Token t = lex_.Next();
      if (t.kind == TokenKind::ArrayEnd) return;
      if (t.IsNumber()) out.push_back(float(t.number));
      else if (t.kind == TokenKind::FloatArray)
        out.insert(out.end(), lex_.FloatArrayValues().begin(), lex_.FloatArrayValues().end());
      else if (t.kind == TokenKind::Error) Fail(t, std::string(t.text));
      else Fail(t, "expected a number or ']' in array, found " + Describe(t));
      if (lex_.ReadFloats(out)) return;
    }
  }

  void ReadIntArrayRest(std::vector<int>& out) {
    for (;;) {
      Token t = lex_.Next();
      if (t.kind == TokenKind::ArrayEnd) return;
      if (IsIntegral(t))
        out.push_back(int(t.number));  // "4.0", binary fixed point / float holding an integer
      else if (t.kind == TokenKind::FloatArray) {
        for (float f : lex_.FloatArrayValues()) {
          if (f != std::floor(f) || std::abs(f) >= 2147483648.0f) Fail(t, "expected integers in array");
          out.push_back(int(f));
        }
      } else if (t.kind == TokenKind::Error) Fail(t, std::string(t.text));
      else Fail(t, "expected an integer or ']' in array, found " + Describe(t));
      bool bad;
      if (lex_.ReadInts(out, &bad)) return;
      if (bad) FailNotInteger("an integer in array");
    }
  }

  void ReadFloatArray(std::vector<float>& out, bool allowBare) {
    out.clear();
    Token t = lex_.Next();
    if (t.kind == TokenKind::ArrayBegin) {
      if (!lex_.ReadFloats(out)) ReadArrayRest(out);
    } else if (t.kind == TokenKind::FloatArray) {
      out = lex_.FloatArrayValues();
    } else if (t.IsNumber() && allowBare) {
      // Bare numbers ("Color 1 0 0", "MotionBegin 0 1").
      out.push_back(float(t.number));
      for (;;) {
        Token n = lex_.Next();
        if (!n.IsNumber()) {
          lex_.Unget(n);
          break;
        }
        out.push_back(float(n.number));
      }
    } else {
      Fail(t, "expected an array of numbers, found " + Describe(t));
    }
  }

  void ReadIntArray(std::vector<int>& out) {
    out.clear();
    Token t = lex_.Next();
    if (t.kind == TokenKind::ArrayBegin) {
      bool bad;
      if (!lex_.ReadInts(out, &bad)) {
        if (bad) FailNotInteger("an integer in array");
        ReadIntArrayRest(out);
      }
    } else if (IsIntegral(t)) {
      out.push_back(int(t.number));
    } else {
      Fail(t, "expected an array of integers, found " + Describe(t));
    }
  }

  void ReadStringArray(std::vector<std::string>& out) {
    out.clear();
    Token t = lex_.Next();
    if (t.kind == TokenKind::String) {
      out.emplace_back(t.text);
      return;
    }
    if (t.kind != TokenKind::ArrayBegin) Fail(t, "expected an array of strings, found " + Describe(t));
    for (;;) {
      Token s = lex_.Next();
      if (s.kind == TokenKind::ArrayEnd) return;
      if (s.kind != TokenKind::String) Fail(s, "expected a string or ']' in array, found " + Describe(s));
      out.emplace_back(s.text);
    }
  }

  std::string ReadString(std::string_view what) {
    Token t = lex_.Next();
    if (t.kind == TokenKind::String) return std::string(t.text);
    if (t.kind == TokenKind::ArrayBegin) {  // ["name"]
      // A token's text lives in the lexer's buffers only until the next
      // token is read, so the name is copied (or the error raised) first.
      Token s = lex_.Next();
      if (s.kind != TokenKind::String) Fail(s, "expected " + std::string(what) + ", found " + Describe(s));
      std::string name(s.text);
      Token e = lex_.Next();
      if (e.kind != TokenKind::ArrayEnd) Fail(e, "expected ']' after " + std::string(what) + ", found " + Describe(e));
      return name;
    }
    Fail(t, "expected " + std::string(what) + ", found " + Describe(t));
  }

  // A bare string where SubdivisionMesh's tags would be is the first
  // parameter name: the tag arrays were left out.
  bool TagsOmitted() {
    Token t = lex_.Next();
    const bool bare = t.kind == TokenKind::String;
    lex_.Unget(t);
    return bare;
  }

  void ParseArguments(const RequestInfo& info, RiRequest& req) {
    req.id = info.id;
    size_t n = info.ArgCount();
    if (req.args.size() < n) req.args.resize(n);
    else req.args.resize(n);
    req.params.params.clear();
    queue_.clear();
    queuePos_ = 0;
    for (size_t k = 0; k < n; ++k) {
      RiArg& a = req.args[k];
      a.kind = info.kinds[k];
      if (info.id == RequestId::SubdivisionMesh && k == 3 && TagsOmitted()) {
        // RISpec: "SubdivisionMesh scheme nverts verts [tags nargs intargs floatargs] params";
        // without tags the parameter list follows the vertices.
        for (size_t j = k; j < n; ++j) {
          req.args[j].kind = info.kinds[j];
          req.args[j].strings.clear(), req.args[j].ints.clear(), req.args[j].floats.clear();
        }
        break;
      }
      bool number = a.kind == ArgKind::Float || a.kind == ArgKind::Int || a.kind == ArgKind::Bound;
      if (!number) EndNumberGroup();
      switch (a.kind) {
        case ArgKind::Float: a.f = float(NextNumber("a number")); break;
        case ArgKind::Int: {
          double v = NextNumber("an integer");
          if (v != std::floor(v) || std::abs(v) > 2147483647.0) {
            Token t;
            throw BadRequest{t, "expected an integer, found " + std::to_string(v)};
          }
          a.i = int(v);
          break;
        }
        case ArgKind::String: a.s = ReadString("a string"); break;
        case ArgKind::Handle: {
          Token t = lex_.Next();
          if (t.kind == TokenKind::Int) {
            a.i = 1;
            a.s = std::to_string(int64_t(t.number));
          } else if (t.kind == TokenKind::String) {
            a.i = 0;
            a.s.assign(t.text);
          } else {
            Fail(t, "expected a handle (integer or string), found " + Describe(t));
          }
          break;
        }
        case ArgKind::FloatArray: ReadFloatArray(a.floats, true); break;
        case ArgKind::IntArray: ReadIntArray(a.ints); break;
        case ArgKind::StringArray: ReadStringArray(a.strings); break;
        case ArgKind::Matrix: {
          ReadFloatArray(a.floats, false);
          if (a.floats.size() != 16) {
            Token t;
            throw BadRequest{t, "expected a matrix of 16 numbers, found " + std::to_string(a.floats.size())};
          }
          break;
        }
        case ArgKind::Bound: {
          a.floats.resize(6);
          for (float& f : a.floats) f = float(NextNumber("6 numbers of a bound"));
          EndNumberGroup();
          break;
        }
        case ArgKind::Basis: {
          Token t = lex_.Next();
          Matrix m{};
          if (t.kind == TokenKind::String) {
            a.s.assign(t.text);
            if (!StandardBasis(a.s, &m)) Fail(t, "unknown basis \"" + a.s + "\"");
            a.floats.assign(m.begin(), m.end());
          } else {
            lex_.Unget(t);
            a.s.clear();
            ReadFloatArray(a.floats, false);
            if (a.floats.size() != 16) Fail(t, "expected a basis name or 16 numbers");
          }
          break;
        }
        case ArgKind::Params: break;
      }
    }
    EndNumberGroup();
    if (info.TakesParams()) {
      // Option and Attribute names scope their parameters ("searchpath:archive").
      std::string_view scope;
      if (info.id == RequestId::Option || info.id == RequestId::Attribute) scope = req.args[0].s;
      ParseParams(req.params, scope, info);
    }
    Token t = lex_.Next();
    if (t.kind != TokenKind::Request && t.kind != TokenKind::End) {
      if (t.kind == TokenKind::Error) Fail(t, std::string(t.text));
      Fail(t, "unexpected " + Describe(t) + " after the arguments");
    }
    lex_.Unget(t);
  }

  void ParseParams(ParamList& list, std::string_view scope, const RequestInfo& info) {
    for (;;) {
      Token t = lex_.Next();
      if (t.kind != TokenKind::String) {
        lex_.Unget(t);
        return;
      }
      Param& p = list.params.emplace_back();
      std::string_view token = t.text;
      if (token.find_first_of(" \t") != std::string_view::npos) {
        std::string why;
        auto d = ParseDeclaration(token, true, &p.name, &why);
        if (!d) Fail(t, why);
        p.decl = *d;
        p.inlineDecl = true;
      } else {
        const Declaration* d = fe_.Dict().Find(scope, token);
        p.name.assign(token);
        if (!d) {
          const SourceLocation at = lex_.Where(t);
          ReadUntypedValues(p, t);
          // RISpec: a shader's own declaration types its parameters.
          if (NamesShader(info.id)) {
            p.untyped = true;
            continue;
          }
          // Another renderer's attribute or option: skipped, the rest applies.
          std::string what = "unknown parameter \"" + p.name + "\"";
          if (!scope.empty()) what += " of \"" + std::string(scope) + "\"";
          fe_.Warn(at, info.name, what + ", skipped");
          list.params.pop_back();
          continue;
        }
        p.decl = *d;
      }
      ReadValues(p, t);
    }
  }

  // Values of an undeclared parameter, typed by how they are written:
  // strings ("a", ["a" "b"]) or numbers (1, [1 2 3], a binary float array).
  void ReadUntypedValues(Param& p, const Token& nameToken) {
    p.decl = Declaration{};
    Token t = lex_.Next();
    if (t.kind == TokenKind::ArrayBegin) {
      Token first = lex_.Next();
      if (first.kind == TokenKind::String) {
        p.decl.type = ParamType::String;
        p.strings.emplace_back(first.text);
        ReadStringsToArrayEnd(p);
        return;
      }
      lex_.Unget(first);
      ReadArrayRest(p.floats);
      return;
    }
    if (t.kind == TokenKind::String) p.decl.type = ParamType::String;
    lex_.Unget(t);
    ReadValues(p, nameToken);
  }

  // The strings of a parameter after '[' up to ']'.
  void ReadStringsToArrayEnd(Param& p) {
    for (;;) {
      Token s = lex_.Next();
      if (s.kind == TokenKind::ArrayEnd) return;
      if (s.kind != TokenKind::String) Fail(s, "parameter \"" + p.name + "\" is a string; found " + Describe(s));
      p.strings.emplace_back(s.text);
    }
  }

  void ReadValues(Param& p, const Token& nameToken) {
    Token t = lex_.Next();
    ParamType type = p.decl.type;
    if (IsStringType(type)) {
      if (t.kind == TokenKind::String) {
        p.strings.emplace_back(t.text);
      } else if (t.kind == TokenKind::ArrayBegin) {
        ReadStringsToArrayEnd(p);
      } else {
        Fail(t, "parameter \"" + p.name + "\" expects strings, found " + Describe(t));
      }
      return;
    }
    if (IsIntType(type)) {
      if (IsIntegral(t)) {
        p.ints.push_back(int(t.number));
      } else if (t.kind == TokenKind::ArrayBegin) {
        bool bad;
        if (!lex_.ReadInts(p.ints, &bad)) {
          if (bad) FailNotInteger("integers for parameter \"" + p.name + "\"");
          ReadIntArrayRest(p.ints);
        }
      } else {
        Fail(t.kind == TokenKind::Request ? nameToken : t,
             "parameter \"" + p.name + "\" expects integers, found " + Describe(t));
      }
      return;
    }
    if (t.IsNumber()) {
      p.floats.push_back(float(t.number));
    } else if (t.kind == TokenKind::ArrayBegin) {
      if (!lex_.ReadFloats(p.floats)) ReadArrayRest(p.floats);
    } else if (t.kind == TokenKind::FloatArray) {
      p.floats = lex_.FloatArrayValues();
    } else {
      Fail(t.kind == TokenKind::Request ? nameToken : t,
           "parameter \"" + p.name + "\" expects numbers, found " + Describe(t));
    }
  }

  Lexer& lex_;
  Frontend& fe_;
  std::vector<float> queue_;
  size_t queuePos_ = 0;
};

}  // namespace

Expected<std::string> ReadRibBytes(const std::string& path, size_t maxBytes) {
  auto source = OpenRibSource(path);
  if (!source) return source.status();
  return ReadAll(**source, path, maxBytes);
}

void ParseRib(Lexer& lexer, Frontend& frontend) { RequestParser(lexer, frontend).Run(); }

Status ParseRibFile(const std::string& path, RiTarget& target, const FrontendOptions& options) {
  Frontend fe(target, options);
  fe.ParseFile(path, SourceLocation{});
  fe.Finish();
  return fe.Result();
}

Status ParseRibString(std::string_view rib, RiTarget& target, const FrontendOptions& options,
                      const std::string& name) {
  Frontend fe(target, options);
  fe.ParseBuffer(rib, name);
  fe.Finish();
  return fe.Result();
}

}  // namespace shl::ri
