#include "renderer/ri/source.h"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace shl::ri {

namespace {

constexpr size_t kInflateChunk = 256 << 10;

// A file or standard input. The first bytes can be peeked at (to detect
// gzip) and are then read again: a pipe cannot seek back.
class FileSource final : public ByteSource {
 public:
  FileSource(FILE* f, bool owned) : f_(f), owned_(owned) {}
  ~FileSource() override {
    if (owned_) std::fclose(f_);
  }
  std::string_view Peek(size_t n) {
    while (head_.size() < n) {
      int c = std::getc(f_);
      if (c == EOF) break;
      head_ += char(c);
    }
    return head_;
  }
  size_t Read(char* buf, size_t n) override {
    size_t got = std::min(n, head_.size() - headRead_);
    std::memcpy(buf, head_.data() + headRead_, got);
    headRead_ += got;
    if (got < n) got += std::fread(buf + got, 1, n - got, f_);
    if (got < n && std::ferror(f_)) failure_ = std::string("read error: ") + std::strerror(errno);
    return got;
  }

 private:
  FILE* f_;
  bool owned_;
  std::string head_;
  size_t headRead_ = 0;
};

class MemorySource final : public ByteSource {
 public:
  explicit MemorySource(std::string_view bytes) : bytes_(bytes) {}
  size_t Read(char* buf, size_t n) override {
    size_t got = std::min(n, bytes_.size());
    if (got) std::memcpy(buf, bytes_.data(), got);
    bytes_.remove_prefix(got);
    return got;
  }

 private:
  std::string_view bytes_;
};

// Inflates the gzip stream of another source (also concatenated members;
// bytes after the last member that are not gzip are ignored).
class GzipSource final : public ByteSource {
 public:
  explicit GzipSource(std::unique_ptr<ByteSource> raw) : raw_(std::move(raw)), in_(kInflateChunk, '\0') {
    if (inflateInit2(&z_, 16 + MAX_WBITS) != Z_OK) Fail("cannot initialise zlib");
    else initialised_ = true;
  }
  ~GzipSource() override {
    if (initialised_) inflateEnd(&z_);
  }
  size_t Read(char* buf, size_t n) override {
    size_t produced = 0;
    while (produced < n && !done_) {
      if (z_.avail_in == 0 && !rawEnd_) Refill();
      if (done_) break;
      uInt room = uInt(std::min<size_t>(n - produced, 1u << 30));
      z_.next_out = reinterpret_cast<Bytef*>(buf + produced);
      z_.avail_out = room;
      int rc = inflate(&z_, Z_NO_FLUSH);
      produced += room - z_.avail_out;
      if (rc == Z_STREAM_END) {
        if (z_.avail_in < 2 && !rawEnd_) Refill();
        if (!done_ && IsGzip(std::string_view(reinterpret_cast<const char*>(z_.next_in), z_.avail_in))) {
          inflateReset(&z_);
        } else {
          done_ = true;
        }
      } else if (rc == Z_BUF_ERROR && z_.avail_in == 0 && rawEnd_) {
        Fail("truncated gzip data");
      } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
        Fail("corrupt gzip data (" + std::string(z_.msg ? z_.msg : "error " + std::to_string(rc)) + ")");
      }
    }
    return produced;
  }

 private:
  void Fail(std::string why) {
    if (failure_.empty()) failure_ = std::move(why);
    done_ = true;
  }
  // Reads more compressed bytes after the unread ones.
  void Refill() {
    size_t left = z_.avail_in;
    if (left) std::memmove(in_.data(), z_.next_in, left);
    size_t want = in_.size() - left;
    size_t got = raw_->Read(in_.data() + left, want);
    if (got < want) {
      rawEnd_ = true;
      if (!raw_->Failure().empty()) Fail(raw_->Failure());
    }
    z_.next_in = reinterpret_cast<Bytef*>(in_.data());
    z_.avail_in = uInt(left + got);
  }

  std::unique_ptr<ByteSource> raw_;
  std::string in_;
  z_stream z_{};
  bool initialised_ = false, rawEnd_ = false, done_ = false;
};

}  // namespace

Expected<std::unique_ptr<ByteSource>> OpenRibSource(const std::string& path) {
  FILE* f = stdin;
  bool owned = false;
  if (path != "-") {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) return MakeError(path + ": is a directory, not a RIB file");
    f = std::fopen(path.c_str(), "rb");
    if (!f) return MakeError(path + ": " + (errno == ENOENT ? std::string("no such file") : std::strerror(errno)));
    owned = true;
  }
  auto file = std::make_unique<FileSource>(f, owned);
  if (IsGzip(file->Peek(2))) return std::unique_ptr<ByteSource>(std::make_unique<GzipSource>(std::move(file)));
  return std::unique_ptr<ByteSource>(std::move(file));
}

std::unique_ptr<ByteSource> BufferSource(std::string_view bytes) {
  auto memory = std::make_unique<MemorySource>(bytes);
  if (IsGzip(bytes)) return std::make_unique<GzipSource>(std::move(memory));
  return memory;
}

Expected<std::string> ReadAll(ByteSource& source, const std::string& name, size_t maxBytes) {
  std::string all;
  for (;;) {
    size_t at = all.size(), want = std::max<size_t>(at, kInflateChunk);
    all.resize(at + want);
    size_t got = source.Read(all.data() + at, want);
    all.resize(at + got);
    if (all.size() > maxBytes) return MakeError(name + ": input exceeds " + std::to_string(maxBytes) + " bytes");
    if (got < want) break;
  }
  if (!source.Failure().empty()) return MakeError(name + ": " + source.Failure());
  return all;
}

}  // namespace shl::ri
