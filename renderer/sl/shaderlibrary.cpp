#include "renderer/sl/shaderlibrary.h"

#include <sys/stat.h>

namespace shl::sl {
namespace {

// Modification time in nanoseconds, -1 if the file does not exist.
int64_t MTime(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return -1;
  return int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
}

std::string Join(const std::string& dir, const std::string& file) {
  if (dir.empty() || dir == ".") return file;
  return dir.back() == '/' ? dir + file : dir + "/" + file;
}

std::vector<std::string> SplitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == ':') {
      if (!cur.empty()) parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) parts.push_back(cur);
  return parts;
}

}  // namespace

ShaderLibrary::ShaderLibrary(std::string defaultPath) : defaultPath_(std::move(defaultPath)) {
  dirs_ = SplitPath(defaultPath_);
}

void ShaderLibrary::SetSearchPath(const std::string& path) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> next;
  for (const std::string& part : SplitPath(path)) {
    if (part == "&") next.insert(next.end(), dirs_.begin(), dirs_.end());
    else if (part == "@") {
      for (const std::string& d : SplitPath(defaultPath_)) next.push_back(d);
    } else {
      next.push_back(part);
    }
  }
  dirs_ = std::move(next);
}

std::string ShaderLibrary::SearchPathString() const {
  std::string s;
  for (const std::string& d : dirs_) s += (s.empty() ? "" : ":") + d;
  return s;
}

void ShaderLibrary::ClearCache() {
  std::lock_guard<std::mutex> lock(mutex_);
  cache_.clear();
}

Expected<std::shared_ptr<const Program>> ShaderLibrary::Load(const std::string& name) {
  std::string base = name;
  for (const char* ext : {".slx", ".sl"}) {
    size_t n = std::char_traits<char>::length(ext);
    if (base.size() > n && base.compare(base.size() - n, n, ext) == 0) {
      base.resize(base.size() - n);
      break;
    }
  }
  if (base.empty()) return Error{"shader name is empty"};
  std::lock_guard<std::mutex> lock(mutex_);
  bool found = false;
  size_t slash = base.rfind('/');
  if (slash != std::string::npos) {
    // A path: looked up as given, not on the search path.
    auto r = LoadFrom(base.substr(0, slash), base.substr(slash + 1), found);
    if (found) return r;
    return Error{"shader '" + name + "' not found (no " + base + ".slx or " + base + ".sl)"};
  }
  for (const std::string& dir : dirs_) {
    auto r = LoadFrom(dir, base, found);
    if (found) return r;
  }
  return Error{"shader '" + name + "' not found in search path '" + SearchPathString() + "'"};
}

Expected<std::shared_ptr<const Program>> ShaderLibrary::LoadFrom(const std::string& dir, const std::string& base,
                                                                bool& found) {
  const std::string stem = Join(dir, base);
  const std::string sl = stem + ".sl", slx = stem + ".slx";
  int64_t slTime = MTime(sl), slxTime = MTime(slx);
  found = slTime >= 0 || slxTime >= 0;
  if (!found) return Error{"not found"};
  auto it = cache_.find(stem);
  if (it != cache_.end() && it->second.slMtime == slTime && it->second.slxMtime == slxTime) return it->second.program;

  std::shared_ptr<const Program> program;
  const bool stale = slTime >= 0 && (slxTime < 0 || slxTime < slTime);
  if (!stale) {
    auto p = LoadSlx(slx);
    if (p) program = std::make_shared<const Program>(std::move(*p));
    else if (slTime < 0) return Error{p.message()};
    // An .slx that no longer loads (older format, damaged) is rebuilt from
    // its source below.
  }
  if (!program) {
    CompileOptions opts = compile_;
    opts.includeDirs.insert(opts.includeDirs.begin(), dir.empty() ? std::string(".") : dir);
    CompileOutput out = CompileFile(sl, opts);
    if (!out.ok()) return Error{out.FirstError()};
    if (out.shaders.empty()) return Error{sl + ": defines no shader"};
    const Program* pick = &out.shaders[0];
    for (const Program& p : out.shaders)
      if (p.name == base) pick = &p;
    program = std::make_shared<const Program>(*pick);
    ++compiles_;
    if (writeSlx_) {
      if (Status s = SaveSlx(*program, slx); !s)
        Warning({}, "cannot cache compiled shader: " + s.message());
      slxTime = MTime(slx);
    }
  }
  cache_[stem] = Entry{program, slTime, slxTime};
  return program;
}

}  // namespace shl::sl
