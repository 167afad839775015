#include "renderer/ri/writer.h"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstring>

#include "renderer/ri/requests.h"
#include "util/atomicfile.h"

namespace shl::ri {

struct RibWriter::Sink {
  std::string* memory = nullptr;
  AtomicFile file;
  bool toStdout = false;
  bool gzip = false;
  bool gzipStarted = false;
  z_stream z{};
  Status status;

  void Raw(const char* data, size_t n) {
    if (!status.ok() || n == 0) return;
    if (memory) {
      memory->append(data, n);
    } else if (toStdout) {
      if (std::fwrite(data, 1, n, stdout) != n) status = MakeError("<stdout>: write error");
    } else {
      status = file.Write(data, n);
    }
  }
  void Write(const char* data, size_t n, bool finish) {
    if (!gzip) return Raw(data, n);
    if (!gzipStarted) {
      if (deflateInit2(&z, 6, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
        status = MakeError("cannot initialise zlib");
        return;
      }
      gzipStarted = true;
    }
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data));
    z.avail_in = uInt(n);
    char out[1 << 16];
    int rc;
    do {
      z.next_out = reinterpret_cast<Bytef*>(out);
      z.avail_out = sizeof out;
      rc = deflate(&z, finish ? Z_FINISH : Z_NO_FLUSH);
      Raw(out, sizeof out - z.avail_out);
    } while (z.avail_out == 0 || (finish && rc != Z_STREAM_END));
    if (finish) {
      deflateEnd(&z);
      gzipStarted = false;
    }
  }
  ~Sink() {
    if (gzipStarted) deflateEnd(&z);
  }
};

RibWriter::RibWriter(std::string* out, WriterOptions options) : options_(options) {
  sink_ = std::make_unique<Sink>();
  sink_->memory = out;
  sink_->gzip = options.gzip;
}

RibWriter::RibWriter(std::unique_ptr<Sink> sink, WriterOptions options) : sink_(std::move(sink)), options_(options) {}

RibWriter::~RibWriter() = default;

Expected<std::unique_ptr<RibWriter>> RibWriter::Open(const std::string& path, WriterOptions options) {
  auto sink = std::make_unique<Sink>();
  sink->gzip = options.gzip;
  if (path == "-") {
    sink->toStdout = true;
  } else if (Status s = sink->file.Open(path); !s) {
    return Error{s.message()};
  }
  return std::unique_ptr<RibWriter>(new RibWriter(std::move(sink), options));
}

Status RibWriter::Close() {
  if (!lineStart_ && !options_.binary) EndLine();
  sink_->Write(buf_.data(), buf_.size(), true);
  buf_.clear();
  if (sink_->toStdout && std::fflush(stdout) != 0 && sink_->status.ok()) sink_->status = MakeError("<stdout>: write error");
  if (sink_->status.ok() && sink_->file.IsOpen()) sink_->status = sink_->file.Commit();
  return sink_->status;
}

void RibWriter::MaybeFlush() {
  if (buf_.size() >= (1 << 20)) {
    sink_->Write(buf_.data(), buf_.size(), false);
    buf_.clear();
  }
}

void RibWriter::Indent() {
  // Capped so absurd nesting cannot blow up the output.
  buf_.append(size_t(2 * std::min(depth_, 32)), ' ');
}

void RibWriter::Sep() {
  if (!options_.binary && !lineStart_) buf_ += ' ';
  lineStart_ = false;
}

void RibWriter::EndLine() {
  if (!options_.binary) buf_ += '\n';
  lineStart_ = true;
}

namespace {

void PutBigEndian(std::string& b, uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) b += char((v >> (8 * i)) & 0xff);
}

int BytesFor(uint64_t n) { return n < (1u << 8) ? 1 : n < (1u << 16) ? 2 : n < (1u << 24) ? 3 : 4; }

void PutFloatBits(std::string& b, float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  PutBigEndian(b, u, 4);
}

}  // namespace

void RibWriter::Word(std::string_view request) {
  if (options_.binary) {
    int code = -1;
    for (int i = 0; i < requestCodes_; ++i)
      if (requestCode_[i] == request) code = i;
    if (code < 0 && requestCodes_ < 256) {
      code = requestCodes_++;
      requestCode_[code].assign(request);
      buf_ += char(0xcc);  // 0314: define request code
      buf_ += char(code);
      String(request);
    }
    if (code >= 0) {
      buf_ += char(0xa6);  // 0246: encoded request
      buf_ += char(code);
    } else {
      buf_ += ' ';
      buf_.append(request);
      buf_ += ' ';
    }
    return;
  }
  if (options_.indent && lineStart_) Indent();
  Sep();
  buf_.append(request);
}

void RibWriter::Number(float f) {
  if (options_.binary) {
    buf_ += char(0xa4);
    PutFloatBits(buf_, f);
    return;
  }
  Sep();
  char tmp[32];
  auto [p, ec] = std::to_chars(tmp, tmp + sizeof tmp, f);
  buf_.append(tmp, p);
}

void RibWriter::Integer(int i) {
  if (options_.binary) {
    // 0200 + w: (w+1)-byte integer.  Readers differ on whether the 1-3
    // byte forms are signed, so those carry only values below 2^(8w+7),
    // which read the same either way; negative values take four bytes.
    int64_t v = i;
    int bytes = (v >= 0 && v < 128) ? 1 : (v >= 0 && v < 32768) ? 2 : (v >= 0 && v < 8388608) ? 3 : 4;
    buf_ += char(0x80 + bytes - 1);
    PutBigEndian(buf_, uint64_t(v), bytes);
    return;
  }
  Sep();
  char tmp[16];
  auto [p, ec] = std::to_chars(tmp, tmp + sizeof tmp, i);
  buf_.append(tmp, p);
}

void RibWriter::String(std::string_view s) {
  if (options_.binary) {
    if (s.size() < 16) {
      buf_ += char(0x90 + s.size());
    } else {
      int bytes = BytesFor(s.size());
      buf_ += char(0xa0 + bytes - 1);
      PutBigEndian(buf_, s.size(), bytes);
    }
    buf_.append(s);
    return;
  }
  Sep();
  buf_ += QuotedRibString(s);
}

std::string QuotedRibString(std::string_view s) {
  std::string q = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': q += "\\\""; break;
      case '\\': q += "\\\\"; break;
      case '\n': q += "\\n"; break;
      case '\t': q += "\\t"; break;
      case '\r': q += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char oct[8];
          std::snprintf(oct, sizeof oct, "\\%03o", c);
          q += oct;
        } else {
          q += char(c);
        }
    }
  }
  return q + '"';
}

void RibWriter::Floats(const std::vector<float>& v) {
  if (options_.binary) {
    int bytes = BytesFor(v.size());
    buf_ += char(0xc8 + bytes - 1);  // 0310 + w: float array
    PutBigEndian(buf_, v.size(), bytes);
    for (float f : v) PutFloatBits(buf_, f);
    MaybeFlush();
    return;
  }
  Sep();
  buf_ += '[';
  char tmp[32];
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) buf_ += ' ';
    auto [p, ec] = std::to_chars(tmp, tmp + sizeof tmp, v[i]);
    buf_.append(tmp, p);
    if ((i & 0xffff) == 0xffff) MaybeFlush();
  }
  buf_ += ']';
}

void RibWriter::Ints(const std::vector<int>& v) {
  Sep();
  buf_ += '[';
  char tmp[16];
  for (size_t i = 0; i < v.size(); ++i) {
    if (options_.binary) {
      Integer(v[i]);
    } else {
      if (i) buf_ += ' ';
      auto [p, ec] = std::to_chars(tmp, tmp + sizeof tmp, v[i]);
      buf_.append(tmp, p);
    }
    if ((i & 0xffff) == 0xffff) MaybeFlush();
  }
  buf_ += ']';
}

void RibWriter::Strings(const std::vector<std::string>& v) {
  Sep();
  buf_ += '[';
  bool first = true;
  for (const std::string& s : v) {
    if (!options_.binary && !first) buf_ += ' ';
    lineStart_ = true;  // no separator after '[' or before the next string (we add one)
    String(s);
    first = false;
  }
  buf_ += ']';
  lineStart_ = false;
}

void RibWriter::Request(const RiRequest& r) {
  const RequestInfo& info = GetRequestInfo(r.id);
  if (r.id == RequestId::ArchiveRecord) {
    // Comments keep their form; "verbatim" text is written as is.
    const std::string& type = r.args[0].s;
    const std::string& text = r.args[1].s;
    if (options_.binary) {
      if (type == "verbatim") buf_ += text;
      else buf_ += (type == "structure" ? "##" : "#") + text + "\n";
      return;
    }
    if (options_.indent) Indent();
    if (type == "verbatim") {
      buf_ += text;
      lineStart_ = text.empty() || text.back() == '\n';
      if (!lineStart_) EndLine();
    } else {
      buf_ += type == "structure" ? "##" : "#";
      buf_ += text;
      EndLine();
    }
    return;
  }
  std::string_view name = info.name;
  bool closes = name.size() > 3 && name.substr(name.size() - 3) == "End" && r.id != RequestId::Else;
  bool opens = name.size() > 5 && name.substr(name.size() - 5) == "Begin";
  if (closes && depth_ > 0) --depth_;
  Word(name);
  for (const RiArg& a : r.args) {
    switch (a.kind) {
      case ArgKind::Float: Number(a.f); break;
      case ArgKind::Int: Integer(a.i); break;
      case ArgKind::String: String(a.s); break;
      case ArgKind::Handle:
        if (a.i) {
          int v = 0;
          auto [p, ec] = std::from_chars(a.s.data(), a.s.data() + a.s.size(), v);
          if (ec == std::errc() && p == a.s.data() + a.s.size()) {
            Integer(v);
            break;
          }
        }
        String(a.s);
        break;
      case ArgKind::FloatArray:
      case ArgKind::Matrix:
      case ArgKind::Bound: Floats(a.floats); break;
      case ArgKind::IntArray: Ints(a.ints); break;
      case ArgKind::StringArray: Strings(a.strings); break;
      case ArgKind::Basis:
        if (!a.s.empty()) String(a.s);
        else Floats(a.floats);
        break;
      case ArgKind::Params: break;
    }
  }
  for (const Param& p : r.params) {
    String(p.Spelling());
    if (IsStringType(p.decl.type)) Strings(p.strings);
    else if (IsIntType(p.decl.type)) Ints(p.ints);
    else Floats(p.floats);
  }
  EndLine();
  if (opens) ++depth_;
  MaybeFlush();
}

}  // namespace shl::ri
