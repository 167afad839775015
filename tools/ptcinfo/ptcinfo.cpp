// ptcinfo: print the header, point count, matrices and per-channel statistics
// of point clouds; --points N dumps points; --json for scripts. A damaged file
// gives a one-line reason (with how many points were readable) and exit 1.
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "ptc/ptcfile.h"
#include "tools/common/toolmain.h"
#include "util/progress.h"

namespace {

using namespace shl;

// Running min/max/mean of one float component (mean in double).
struct Stat {
  float lo = std::numeric_limits<float>::infinity();
  float hi = -std::numeric_limits<float>::infinity();
  double sum = 0;
  uint64_t nonFinite = 0;
  void Add(float v) {
    if (!std::isfinite(v)) {
      ++nonFinite;
      return;
    }
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    sum += v;
  }
};

struct Summary {
  PtcHeader header;
  bool gzip = false;
  uint64_t points = 0;
  Stat radius;
  std::vector<Stat> data;  // one per float of user data
  std::vector<std::vector<float>> dump;  // first N points: p n r data...
};

std::string Json(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v + 0.0);  // no "-0"
  return buf;
}
std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 32) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}
template <typename It>
std::string JsonArray(It begin, It end) {
  std::string s = "[";
  for (It i = begin; i != end; ++i) s += (i == begin ? "" : ", ") + Json(*i);
  return s + "]";
}

Summary Summarise(const std::string& path, int dumpCount, bool quiet) {
  PtcReader reader = Require(PtcReader::Open(path));
  Summary s;
  s.header = reader.header();
  s.gzip = reader.compressed();
  const int ds = s.header.datasize;
  s.data.resize(size_t(ds));
  std::vector<float> rec(size_t(7 + ds));
  ProgressBar bar(path, s.header.numPoints, quiet ? ProgressBar::Mode::Never : ProgressBar::Mode::Auto);
  for (;;) {
    Expected<bool> more = reader.ReadPoint(&rec[0], &rec[3], &rec[6], rec.data() + 7);
    if (!more) {
      std::string m = more.message();
      if (m.find("readable") == std::string::npos)
        m += " (" + std::to_string(s.points) + " of " + std::to_string(s.header.numPoints) + " points readable)";
      throw ToolError(m);
    }
    if (!*more) break;
    s.radius.Add(rec[6]);
    for (int k = 0; k < ds; ++k) s.data[size_t(k)].Add(rec[size_t(7 + k)]);
    if (s.points < uint64_t(dumpCount)) s.dump.push_back(rec);
    ++s.points;
    if ((s.points & 4095) == 0) bar.Update(4096);
  }
  return s;
}


void PrintMatrix(const char* label, const std::array<float, 16>& m) {
  for (int r = 0; r < 4; ++r)
    // + 0.0f turns -0 into 0 for display.
    std::printf("  %-11s %12.6g %12.6g %12.6g %12.6g\n", r == 0 ? label : "", m[4 * r] + 0.0f, m[4 * r + 1] + 0.0f,
                m[4 * r + 2] + 0.0f, m[4 * r + 3] + 0.0f);
}

void PrintText(const std::string& path, const Summary& s) {
  const PtcHeader& h = s.header;
  std::printf("%s\n", path.c_str());
  std::printf("  %-11s %d%s\n", "version", h.version, s.gzip ? " (gzip)" : "");
  std::printf("  %-11s %llu\n", "points", static_cast<unsigned long long>(s.points));
  std::printf("  %-11s (%g %g %g) - (%g %g %g)\n", "bbox", h.bbox[0], h.bbox[1], h.bbox[2], h.bbox[3], h.bbox[4],
              h.bbox[5]);
  PrintMatrix("world2eye", h.world2eye);
  PrintMatrix("world2ndc", h.world2ndc);
  std::printf("  %-11s %g x %g, pixel aspect %g\n", "format", h.format[0], h.format[1], h.format[2]);
  if (h.version == 2) std::printf("  %-11s %g\n", "max radius", h.maxRadius);
  std::printf("  %-11s %d floats per point, %zu bytes per record\n", "datasize", h.datasize,
              PtcRecordBytes(h.datasize));
  if (s.points) std::printf("  %-11s min %g  max %g  mean %g\n", "radius", s.radius.lo, s.radius.hi,
                            s.radius.sum / double(s.points));
  std::printf("  channels    %zu\n", h.variables.size());
  for (const PtcVariable& v : h.variables) {
    std::printf("    %-16s %-7s", v.name.c_str(), std::string(PtcTypeName(v.type)).c_str());
    for (int k = 0; k < v.size(); ++k) {
      const Stat& st = s.data[size_t(v.offset + k)];
      const char* indent = k == 0 ? "" : "                            ";
      if (s.points == 0) {
        std::printf("%s  (no points)\n", indent);
        break;
      }
      const uint64_t finite = s.points - std::min(st.nonFinite, s.points);
      std::printf("%s  min %-12g max %-12g mean %-12g", indent, st.lo, st.hi,
                  finite ? st.sum / double(finite) : NAN);
      if (st.nonFinite) std::printf(" (%llu non-finite)", static_cast<unsigned long long>(st.nonFinite));
      std::printf("\n");
    }
  }
  for (size_t i = 0; i < s.dump.size(); ++i) {
    const std::vector<float>& r = s.dump[i];
    std::printf("  point %zu: P (%g %g %g) N (%g %g %g) r %g", i, r[0], r[1], r[2], r[3], r[4], r[5], r[6]);
    if (r.size() > 7) std::printf(" data");
    for (size_t k = 7; k < r.size(); ++k) std::printf(" %g", r[k]);
    std::printf("\n");
  }
}

std::string JsonSummary(const std::string& path, const Summary& s) {
  const PtcHeader& h = s.header;
  std::string j = "{\"file\": " + JsonString(path);
  j += ", \"version\": " + std::to_string(h.version);
  j += std::string(", \"gzip\": ") + (s.gzip ? "true" : "false");
  j += ", \"points\": " + std::to_string(s.points);
  j += ", \"bbox\": " + JsonArray(h.bbox.begin(), h.bbox.end());
  j += ", \"world2eye\": " + JsonArray(h.world2eye.begin(), h.world2eye.end());
  j += ", \"world2ndc\": " + JsonArray(h.world2ndc.begin(), h.world2ndc.end());
  j += ", \"format\": " + JsonArray(h.format.begin(), h.format.end());
  j += ", \"datasize\": " + std::to_string(h.datasize);
  if (s.points)
    j += ", \"radius\": {\"min\": " + Json(s.radius.lo) + ", \"max\": " + Json(s.radius.hi) +
         ", \"mean\": " + Json(s.radius.sum / double(s.points)) + "}";
  j += ", \"channels\": [";
  for (size_t i = 0; i < h.variables.size(); ++i) {
    const PtcVariable& v = h.variables[i];
    std::vector<double> lo, hi, mean;
    for (int k = 0; k < v.size(); ++k) {
      const Stat& st = s.data[size_t(v.offset + k)];
      const uint64_t n = s.points - std::min(st.nonFinite, s.points);
      lo.push_back(n ? st.lo : NAN);
      hi.push_back(n ? st.hi : NAN);
      mean.push_back(n ? st.sum / double(n) : NAN);
    }
    j += std::string(i ? ", " : "") + "{\"name\": " + JsonString(v.name) + ", \"type\": " +
         JsonString(std::string(PtcTypeName(v.type))) + ", \"offset\": " + std::to_string(v.offset) +
         ", \"min\": " + JsonArray(lo.begin(), lo.end()) + ", \"max\": " + JsonArray(hi.begin(), hi.end()) +
         ", \"mean\": " + JsonArray(mean.begin(), mean.end()) + "}";
  }
  j += "]";
  if (!s.dump.empty()) {
    j += ", \"dump\": [";
    for (size_t i = 0; i < s.dump.size(); ++i) {
      const std::vector<float>& r = s.dump[i];
      j += std::string(i ? ", " : "") + "{\"position\": " + JsonArray(r.begin(), r.begin() + 3) +
           ", \"normal\": " + JsonArray(r.begin() + 3, r.begin() + 6) + ", \"radius\": " + Json(r[6]) +
           ", \"data\": " + JsonArray(r.begin() + 7, r.end()) + "}";
    }
    j += "]";
  }
  return j + "}";
}

}  // namespace

int main(int argc, char** argv) {
  shl::Tool tool("ptcinfo", "Print the header, channels and statistics of RenderMan point clouds (.ptc)");
  std::vector<std::string> files;
  int dumpCount = 0;
  bool json = false;
  tool.app().add_option("files", files, "point cloud files (plain or gzip)")->required();
  tool.app().add_option("--points", dumpCount, "also print the first N points")->check(shl::NonNegative());
  tool.app().add_flag("--json", json, "one JSON object per file (a JSON array for several files)");
  return tool.Run(argc, argv, [&] {
    int failures = 0;
    std::vector<std::string> objects;
    for (const std::string& f : files) {
      try {
        Summary s = Summarise(f, dumpCount, tool.quiet() || json);
        if (json) objects.push_back(JsonSummary(f, s));
        else PrintText(f, s);
      } catch (const shl::ToolError& e) {
        // One line per damaged file; carry on with the others.
        std::fprintf(stderr, "ptcinfo: %s\n", e.what());
        ++failures;
      }
    }
    if (json) {
      if (files.size() == 1 && objects.size() == 1) {
        std::printf("%s\n", objects[0].c_str());
      } else {
        std::printf("[");
        for (size_t i = 0; i < objects.size(); ++i) std::printf("%s%s", i ? ",\n " : "", objects[i].c_str());
        std::printf("]\n");
      }
    }
    std::fflush(stdout);
    return failures ? 1 : 0;
  });
}
