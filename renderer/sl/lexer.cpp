#include "renderer/sl/lexer.h"

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace shl::sl {

const std::string& SourceFiles::Add(const std::string& name, std::string text) {
  return files_[name] = std::move(text);
}

std::string SourceFiles::Line(const std::string& name, int line) const {
  auto it = files_.find(name);
  if (it == files_.end() || line <= 0) return {};
  const std::string& t = it->second;
  size_t pos = 0;
  for (int l = 1; l < line; ++l) {
    pos = t.find('\n', pos);
    if (pos == std::string::npos) return {};
    ++pos;
  }
  size_t end = t.find('\n', pos);
  return t.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
}

std::string SourceFiles::Format(const Diagnostic& d) const {
  std::string out = d.ToString();
  std::string line = Line(d.where.file, d.where.line);
  if (!line.empty() && d.where.column > 0) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // Control bytes (escape sequences in a binary file) are not sent to the terminal.
    for (char& c : line)
      if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f) c = '?';
    out += "\n    " + line + "\n    ";
    for (int i = 1; i < d.where.column && i <= int(line.size()); ++i)
      out += line[i - 1] == '\t' ? '\t' : ' ';
    out += '^';
  }
  return out;
}

namespace {

// Punctuators, longest first so the scanner can match greedily.
const char* const kPuncts[] = {"+=", "-=", "*=", "/=", "==", "!=", "<=", ">=", "&&", "||",
                               "##", "+", "-", "*", "/", "=", "<", ">", "!", "(", ")",
                               "{", "}", "[", "]", ";", ",", ".", "^", "?", ":", "#"};

}  // namespace

std::vector<Token> Lex(const std::string& file, const std::string& text,
                       Diagnostics& diags) {
  std::vector<Token> out;
  size_t i = 0, n = text.size();
  int line = 1, col = 1;
  bool lineStart = true;
  auto advance = [&](size_t k) {
    for (size_t j = 0; j < k && i < n; ++j, ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
  };
  while (i < n) {
    char c = text[i];
    if (c == '\n') {
      advance(1);
      lineStart = true;
      continue;
    }
    if (c == '\\' && i + 1 < n && (text[i + 1] == '\n' || text[i + 1] == '\r')) {
      advance(text[i + 1] == '\r' && i + 2 < n && text[i + 2] == '\n' ? 3 : 2);
      continue;  // line continuation: not a new line for directives
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      advance(1);
      continue;
    }
    if (c == '/' && i + 1 < n && text[i + 1] == '/') {
      while (i < n && text[i] != '\n') advance(1);
      continue;
    }
    if (c == '/' && i + 1 < n && text[i + 1] == '*') {
      SourceLocation start{file, line, col};
      advance(2);
      while (i < n && !(text[i] == '*' && i + 1 < n && text[i + 1] == '/')) advance(1);
      if (i >= n) {
        diags.Error(start, "unterminated comment");
        break;
      }
      advance(2);
      continue;
    }
    Token t;
    t.loc = {file, line, col};
    t.lineStart = lineStart;
    lineStart = false;
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t s = i;
      while (i < n && (std::isalnum(static_cast<unsigned char>(text[i])) || text[i] == '_')) advance(1);
      t.kind = Tok::Ident;
      t.text = text.substr(s, i - s);
    } else if (std::isdigit(static_cast<unsigned char>(c)) ||
               (c == '.' && i + 1 < n && std::isdigit(static_cast<unsigned char>(text[i + 1])))) {
      size_t s = i;
      while (i < n && std::isdigit(static_cast<unsigned char>(text[i]))) advance(1);
      if (i < n && text[i] == '.') {
        advance(1);
        while (i < n && std::isdigit(static_cast<unsigned char>(text[i]))) advance(1);
      }
      if (i < n && (text[i] == 'e' || text[i] == 'E')) {
        size_t save = i;
        int sl = line, sc = col;
        advance(1);
        if (i < n && (text[i] == '+' || text[i] == '-')) advance(1);
        if (i < n && std::isdigit(static_cast<unsigned char>(text[i]))) {
          while (i < n && std::isdigit(static_cast<unsigned char>(text[i]))) advance(1);
        } else {
          i = save, line = sl, col = sc;  // "1e" followed by something else
        }
      }
      if (i < n && (text[i] == 'f' || text[i] == 'F')) advance(1);
      t.kind = Tok::Number;
      t.text = text.substr(s, i - s);
      t.number = std::strtod(t.text.c_str(), nullptr);
    } else if (c == '"') {
      advance(1);
      t.kind = Tok::String;
      bool closed = false;
      while (i < n && text[i] != '\n') {
        char d = text[i];
        if (d == '"') {
          advance(1);
          closed = true;
          break;
        }
        if (d == '\\' && i + 1 < n) {
          char e = text[i + 1];
          advance(2);
          switch (e) {
            case 'n': t.text += '\n'; break;
            case 't': t.text += '\t'; break;
            case '\\': t.text += '\\'; break;
            case '"': t.text += '"'; break;
            case '\n': break;
            default: t.text += '\\'; t.text += e;
          }
          continue;
        }
        t.text += d;
        advance(1);
      }
      if (!closed) diags.Error(t.loc, "unterminated string literal");
    } else {
      bool found = false;
      for (const char* p : kPuncts) {
        size_t len = std::char_traits<char>::length(p);
        if (text.compare(i, len, p) == 0) {
          t.kind = Tok::Punct;
          t.text = p;
          advance(len);
          found = true;
          break;
        }
      }
      if (!found) {
        std::string shown = std::isprint(static_cast<unsigned char>(c))
                                ? std::string("'") + c + "'"
                                : "byte " + std::to_string(static_cast<unsigned char>(c));
        diags.Error(t.loc, "unexpected character " + shown);
        advance(1);
        continue;
      }
    }
    out.push_back(std::move(t));
  }
  return out;
}

namespace {

struct Macro {
  bool functionLike = false;
  std::vector<std::string> params;
  std::vector<Token> body;
};

class Preprocessor {
 public:
  Preprocessor(const PreprocessOptions& o, SourceFiles& f, Diagnostics& d)
      : opt_(o), files_(f), diags_(d) {
    for (auto& [name, value] : o.defines) {
      Diagnostics ignore;
      Macro m;
      m.body = Lex("<command line>", value.empty() ? "1" : value, ignore);
      macros_[name] = std::move(m);
    }
  }

  void File(const std::string& name, const std::string& text, int depth) {
    const std::string& stored = files_.Add(name, text);
    std::vector<Token> toks = Lex(name, stored, diags_);
    struct Cond {
      bool active;      // this branch is being emitted
      bool taken;       // some branch of this #if was taken
      bool parentActive;
    };
    std::vector<Cond> conds;
    auto active = [&] { return conds.empty() || conds.back().active; };
    size_t i = 0;
    while (i < toks.size()) {
      if (tooMany_) return;
      const Token& t = toks[i];
      if (t.kind == Tok::Punct && t.text == "#" && t.lineStart) {
        // Collect the directive's tokens (to the end of the line).
        size_t j = i + 1;
        std::vector<Token> line;
        while (j < toks.size() && !toks[j].lineStart) line.push_back(toks[j++]);
        i = j;
        if (line.empty()) continue;
        const std::string& d = line[0].text;
        if (d == "ifdef" || d == "ifndef") {
          bool def = line.size() > 1 && macros_.count(line[1].text);
          if (line.size() < 2) Error(line[0].loc, "#" + d + " needs a macro name");
          bool on = active() && (d == "ifdef" ? def : !def);
          conds.push_back({on, on, active()});
        } else if (d == "if") {
          bool on = active() && EvalCondition(line, 1);
          conds.push_back({on, on, active()});
        } else if (d == "elif") {
          if (conds.empty()) { Error(line[0].loc, "#elif without #if"); continue; }
          Cond& c = conds.back();
          bool on = c.parentActive && !c.taken && EvalCondition(line, 1);
          c.active = on;
          c.taken = c.taken || on;
        } else if (d == "else") {
          if (conds.empty()) { Error(line[0].loc, "#else without #if"); continue; }
          Cond& c = conds.back();
          c.active = c.parentActive && !c.taken;
          c.taken = true;
        } else if (d == "endif") {
          if (conds.empty()) { Error(line[0].loc, "#endif without #if"); continue; }
          conds.pop_back();
        } else if (!active()) {
          continue;
        } else if (d == "define") {
          Define(line);
        } else if (d == "undef") {
          if (line.size() > 1) macros_.erase(line[1].text);
        } else if (d == "include") {
          Include(line, name, depth);
        } else if (d == "pragma" || d == "line" || d == "ident") {
          // Nothing to do: no pragmas are defined.
        } else if (d == "error") {
          Error(line[0].loc, "#error directive");
        } else {
          Error(line[0].loc, "unknown preprocessor directive '#" + d + "'");
        }
        continue;
      }
      if (!active()) {
        ++i;
        continue;
      }
      i = ExpandAt(toks, i, {}, out_, 0);
    }
    if (!conds.empty()) Error({name, int(toks.empty() ? 1 : toks.back().loc.line), 0},
                              "missing #endif");
  }

  std::vector<Token> Take() {
    Token end;
    end.kind = Tok::End;
    end.loc = out_.empty() ? SourceLocation{} : out_.back().loc;
    out_.push_back(end);
    return std::move(out_);
  }

 private:
  void Error(SourceLocation loc, std::string msg) { diags_.Error(std::move(loc), std::move(msg)); }

  void Emit(std::vector<Token>& out, Token t) {
    if (out.size() + out_.size() >= opt_.maxTokens) {
      if (!tooMany_) Error(t.loc, "too many tokens after macro expansion");
      tooMany_ = true;
      return;
    }
    out.push_back(std::move(t));
  }

  // Expands the token at toks[i] into out; returns the index after what it consumed.
  size_t ExpandAt(const std::vector<Token>& toks, size_t i, const std::set<std::string>& hide,
                  std::vector<Token>& out, int depth) {
    const Token& t = toks[i];
    auto it = t.kind == Tok::Ident ? macros_.find(t.text) : macros_.end();
    if (it == macros_.end() || hide.count(t.text) || depth > 64 || tooMany_) {
      Emit(out, t);
      return i + 1;
    }
    const Macro& m = it->second;
    std::vector<Token> body;
    size_t next = i + 1;
    if (m.functionLike) {
      if (next >= toks.size() || toks[next].text != "(" || toks[next].kind != Tok::Punct) {
        Emit(out, t);  // a function-like macro name without arguments is just a name
        return i + 1;
      }
      std::vector<std::vector<Token>> args(1);
      int level = 0;
      size_t j = next + 1;
      for (; j < toks.size(); ++j) {
        const Token& a = toks[j];
        if (a.kind == Tok::Punct && a.text == "(") ++level;
        if (a.kind == Tok::Punct && a.text == ")") {
          if (level == 0) break;
          --level;
        }
        if (a.kind == Tok::Punct && a.text == "," && level == 0) {
          args.emplace_back();
          continue;
        }
        args.back().push_back(a);
      }
      if (j >= toks.size()) {
        Error(t.loc, "unterminated arguments of macro '" + t.text + "'");
        return toks.size();
      }
      next = j + 1;
      if (args.size() == 1 && args[0].empty() && m.params.empty()) args.clear();
      if (args.size() != m.params.size()) {
        Error(t.loc, "macro '" + t.text + "' takes " + std::to_string(m.params.size()) +
                         " arguments, got " + std::to_string(args.size()));
        return next;
      }
      for (const Token& b : m.body) {
        size_t p = 0;
        while (p < m.params.size() && !(b.kind == Tok::Ident && b.text == m.params[p])) ++p;
        if (p < m.params.size()) {
          for (Token a : args[p]) {
            a.loc = t.loc;
            body.push_back(a);
          }
        } else {
          body.push_back(b);
        }
      }
    } else {
      body = m.body;
    }
    for (Token& b : body) b.loc = t.loc, b.lineStart = false;
    std::set<std::string> inner = hide;
    inner.insert(t.text);
    for (size_t k = 0; k < body.size() && !tooMany_;) k = ExpandAt(body, k, inner, out, depth + 1);
    return next;
  }

  void Define(const std::vector<Token>& line) {
    if (line.size() < 2 || line[1].kind != Tok::Ident) {
      Error(line[0].loc, "#define needs a macro name");
      return;
    }
    Macro m;
    size_t k = 2;
    // Function-like only when '(' follows the name without a space.
    if (k < line.size() && line[k].text == "(" && line[k].loc.line == line[1].loc.line &&
        line[k].loc.column == line[1].loc.column + int(line[1].text.size())) {
      m.functionLike = true;
      ++k;
      while (k < line.size() && line[k].text != ")") {
        if (line[k].kind == Tok::Ident) m.params.push_back(line[k].text);
        else if (line[k].text != ",") Error(line[k].loc, "bad macro parameter list");
        ++k;
      }
      if (k >= line.size()) {
        Error(line[1].loc, "unterminated macro parameter list");
        return;
      }
      ++k;
    }
    m.body.assign(line.begin() + k, line.end());
    macros_[line[1].text] = std::move(m);
  }

  void Include(const std::vector<Token>& line, const std::string& from, int depth) {
    std::string target;
    if (line.size() >= 2 && line[1].kind == Tok::String) {
      target = line[1].text;
    } else if (line.size() >= 3 && line[1].text == "<") {
      for (size_t k = 2; k < line.size() && line[k].text != ">"; ++k) target += line[k].text;
    }
    if (target.empty()) {
      Error(line[0].loc, "#include expects \"file\" or <file>");
      return;
    }
    if (depth >= opt_.maxIncludeDepth) {
      Error(line[0].loc, "#include nested too deeply");
      return;
    }
    namespace fs = std::filesystem;
    std::vector<fs::path> candidates;
    candidates.push_back(fs::path(from).parent_path() / target);
    for (const auto& dir : opt_.includeDirs) candidates.push_back(fs::path(dir) / target);
    for (const auto& p : candidates) {
      std::error_code ec;
      if (!fs::is_regular_file(p, ec)) continue;
      std::ifstream in(p, std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      File(p.lexically_normal().string(), ss.str(), depth + 1);
      return;
    }
    Error(line[1].loc, "cannot find include file '" + target + "'");
  }

  // #if expressions: integers, defined(X), !, &&, ||, ==, !=, <, >, <=, >=, parentheses.
  bool EvalCondition(const std::vector<Token>& line, size_t start) {
    std::vector<Token> expanded;
    for (size_t k = start; k < line.size();) {
      if (line[k].text == "defined") {
        size_t a = k + 1;
        bool paren = a < line.size() && line[a].text == "(";
        if (paren) ++a;
        Token v;
        v.kind = Tok::Number;
        v.loc = line[k].loc;
        v.number = a < line.size() && macros_.count(line[a].text) ? 1 : 0;
        expanded.push_back(v);
        k = a + 1 + (paren ? 1 : 0);
        continue;
      }
      k = ExpandAt(line, k, {}, expanded, 0);
    }
    size_t p = 0;
    bool ok = true;
    double v = CondOr(expanded, p, ok, 0);
    if (!ok || p != expanded.size()) {
      Error(line[0].loc, "cannot evaluate #if expression");
      return false;
    }
    return v != 0;
  }
  double CondPrimary(const std::vector<Token>& t, size_t& p, bool& ok, int depth) {
    if (p >= t.size() || depth > 100) { ok = false; return 0; }
    const Token& k = t[p++];
    if (k.text == "!") return CondPrimary(t, p, ok, depth + 1) == 0;
    if (k.text == "-") return -CondPrimary(t, p, ok, depth + 1);
    if (k.text == "(") {
      double v = CondOr(t, p, ok, depth + 1);
      if (p < t.size() && t[p].text == ")") ++p; else ok = false;
      return v;
    }
    if (k.kind == Tok::Number) return k.number;
    if (k.kind == Tok::Ident) return 0;  // undefined identifiers are 0, as in C
    ok = false;
    return 0;
  }
  double CondCompare(const std::vector<Token>& t, size_t& p, bool& ok, int depth) {
    double a = CondPrimary(t, p, ok, depth);
    while (ok && p < t.size()) {
      const std::string& o = t[p].text;
      if (o != "==" && o != "!=" && o != "<" && o != ">" && o != "<=" && o != ">=") break;
      ++p;
      double b = CondPrimary(t, p, ok, depth);
      a = o == "==" ? a == b : o == "!=" ? a != b : o == "<" ? a < b : o == ">" ? a > b
          : o == "<=" ? a <= b : a >= b;
    }
    return a;
  }
  double CondAnd(const std::vector<Token>& t, size_t& p, bool& ok, int depth) {
    double a = CondCompare(t, p, ok, depth);
    while (ok && p < t.size() && t[p].text == "&&") {
      ++p;
      double b = CondCompare(t, p, ok, depth);
      a = (a != 0 && b != 0);
    }
    return a;
  }
  double CondOr(const std::vector<Token>& t, size_t& p, bool& ok, int depth) {
    double a = CondAnd(t, p, ok, depth);
    while (ok && p < t.size() && t[p].text == "||") {
      ++p;
      double b = CondAnd(t, p, ok, depth);
      a = (a != 0 || b != 0);
    }
    return a;
  }

  const PreprocessOptions& opt_;
  SourceFiles& files_;
  Diagnostics& diags_;
  std::map<std::string, Macro> macros_;
  std::vector<Token> out_;
  bool tooMany_ = false;
};

}  // namespace

std::vector<Token> Preprocess(const std::string& name, const std::string& text,
                              const PreprocessOptions& options, SourceFiles& files,
                              Diagnostics& diags) {
  Preprocessor pp(options, files, diags);
  pp.File(name, text, 0);
  return pp.Take();
}

}  // namespace shl::sl
