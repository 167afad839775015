// bkminfo: describe a brick map and probe it with lookups.
//   bkminfo map.bkm [--json] [--verify]
//   bkminfo map.bkm --lookup 0.1,0.2,0.3,0,0,1,0.01 [--lookup ...] [--lookup-file queries.txt]
// Each query is x,y,z,nx,ny,nz,radius (commas or white space); the answer is
// one line per query with every channel value (or "none" without data).
// Exits 1 if a brick needed by a lookup turned out to be damaged.
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "brickmap/brickmap.h"
#include "tools/common/toolmain.h"
#include "util/filecheck.h"

namespace {

using namespace shl;

struct Query {
  Vec3 p, n;
  float radius;
};

// Parses "x,y,z,nx,ny,nz,radius" (numbers separated by one comma and/or
// white space); returns what is wrong with it, empty for a good query.
std::string ParseQuery(const std::string& text, Query& q) {
  static constexpr const char* kNames[7] = {"x", "y", "z", "nx", "ny", "nz", "radius"};
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  float v[7];
  const char* p = text.c_str();
  for (int i = 0; i < 7; ++i) {
    while (blank(*p)) ++p;
    if (i > 0 && *p == ',')
      for (++p; blank(*p);) ++p;
    if (*p == '\0') return "expected 7 numbers x,y,z,nx,ny,nz,radius, got " + std::to_string(i);
    const std::string word(p, std::strcspn(p, ", \t\r"));
    if (word.empty()) return std::string(kNames[i]) + " is missing";
    char* end = nullptr;
    errno = 0;
    v[i] = std::strtof(p, &end);
    // The word may come from a binary file named by mistake: quoted printable.
    if (end != p + word.size()) return std::string(kNames[i]) + " '" + PrintableText(word) + "' is not a number";
    if (!std::isfinite(v[i]) || errno == ERANGE)
      return std::string(kNames[i]) + " '" + PrintableText(word) + "' is not a finite float";
    p = end;
  }
  while (blank(*p)) ++p;
  if (*p != '\0') return "more than 7 numbers (x,y,z,nx,ny,nz,radius)";
  if (v[6] < 0) return "radius must not be negative";
  q = {Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5]), v[6]};
  return {};
}

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

}  // namespace

int main(int argc, char** argv) {
  Tool tool("bkminfo", "Print the levels, bricks and channels of a brick map, or look values up in it");
  std::string file, lookupFile;
  std::vector<std::string> lookups;
  bool json = false, verify = false, noLerp = false;
  double cacheMB = 512;
  CLI::App& app = tool.app();
  app.add_option("file", file, "brick map (.bkm)")->required();
  app.add_flag("--json", json, "machine-readable output");
  app.add_flag("--verify", verify, "read every brick and check its checksum");
  app.add_option("--lookup", lookups, "x,y,z,nx,ny,nz,radius: print the looked-up channel values");
  app.add_option("--lookup-file", lookupFile, "file with one x,y,z,nx,ny,nz,radius query per line");
  app.add_flag("--no-lerp", noLerp, "lookups use the nearest level only (texture3d lerp 0)");
  app.add_option("--cache-mb", cacheMB, "memory for decoded bricks")->capture_default_str();
  return tool.Run(argc, argv, [&] {
    std::vector<Query> queries;
    for (const std::string& l : lookups) {
      Query q;
      if (const std::string why = ParseQuery(l, q); !why.empty()) throw ToolError("--lookup " + l + ": " + why);
      queries.push_back(q);
    }
    if (!lookupFile.empty()) {
      Require(CheckRegularFile(lookupFile));  // read whole: not /dev/zero
      std::ifstream in(lookupFile);
      if (!in) throw ToolError(lookupFile + ": cannot open: " + std::strerror(errno));
      std::string line;
      for (int lineNo = 1; std::getline(in, line); ++lineNo) {
        const size_t first = line.find_first_not_of(" \t\r");
        if (first == std::string::npos || line[first] == '#') continue;
        Query q;
        if (const std::string why = ParseQuery(line, q); !why.empty())
          throw ToolError(lookupFile + ":" + std::to_string(lineNo) + ": " + why);
        queries.push_back(q);
      }
      if (in.bad()) throw ToolError(lookupFile + ": read failed");
    }
    // With --lookup or --lookup-file the output is the answers only (no lines
    // at all for a query file without queries), so scripts can rely on it.
    const bool lookupMode = !lookups.empty() || !lookupFile.empty();
    auto map = Require(BrickMap::Open(file, {.cacheMB = cacheMB}));
    if (verify) Require(map->Verify());
    const BrickMapInfo& info = map->Info();
    std::vector<float> values(info.stride);

    if (lookupMode && !json) {
      for (const Query& q : queries) {
        if (!map->Lookup(q.p, q.n, q.radius, !noLerp, values.data())) {
          std::printf("none\n");
          continue;
        }
        for (int c = 0; c < info.stride; ++c) std::printf(c ? " %.9g" : "%.9g", values[c]);
        std::printf("\n");
      }
      // A damaged brick read on demand was reported and read as empty.
      return tool.errorsReported() ? 1 : 0;
    }
    uint64_t bricks = 0, voxels = 0;
    for (int d = 0; d < info.levels; ++d) bricks += info.bricksPerLevel[d], voxels += info.voxelsPerLevel[d];
    const DVec3 hi = info.origin + info.size;
    if (json) {
      std::printf("{\n  \"file\": %s,\n  \"fileSize\": %" PRIu64 ",\n", JsonString(file).c_str(), info.fileSize);
      std::printf("  \"bounds\": [%.9g, %.9g, %.9g, %.9g, %.9g, %.9g],\n", info.origin.x, info.origin.y,
                  info.origin.z, hi.x, hi.y, hi.z);
      std::printf("  \"geometry\": %s,\n  \"maxError\": %.9g,\n  \"radiusScale\": %.9g,\n",
                  info.hasNormals ? "true" : "false", info.maxError, info.radiusScale);
      std::printf("  \"channels\": [");
      for (size_t c = 0, offset = 0; c < info.channels.size(); offset += ChannelTypeSize(info.channels[c].type), ++c)
        std::printf("%s{\"name\": %s, \"type\": \"%s\", \"offset\": %zu}", c ? ", " : "",
                    JsonString(info.channels[c].name).c_str(), ChannelTypeName(info.channels[c].type), offset);
      std::printf("],\n  \"levels\": [");
      for (int d = 0; d < info.levels; ++d)
        std::printf("%s{\"level\": %d, \"bricks\": %" PRIu64 ", \"voxels\": %" PRIu64 ", \"voxelSize\": %.9g}",
                    d ? ", " : "", d, info.bricksPerLevel[d], info.voxelsPerLevel[d], info.VoxelSize(d));
      std::printf("],\n  \"bricks\": %" PRIu64 ",\n  \"voxels\": %" PRIu64, bricks, voxels);
      if (lookupMode) {
        std::printf(",\n  \"lookups\": [");
        for (size_t i = 0; i < queries.size(); ++i) {
          const Query& q = queries[i];
          const bool found = map->Lookup(q.p, q.n, q.radius, !noLerp, values.data());
          std::printf("%s\n    {\"query\": [%.9g, %.9g, %.9g, %.9g, %.9g, %.9g, %.9g], \"found\": %s, \"values\": [",
                      i ? "," : "", q.p.x, q.p.y, q.p.z, q.n.x, q.n.y, q.n.z, q.radius, found ? "true" : "false");
          for (int c = 0; c < info.stride; ++c) std::printf(c ? ", %.9g" : "%.9g", values[c]);
          std::printf("]}");
        }
        std::printf("\n  ]");
      }
      std::printf("\n}\n");
      return tool.errorsReported() ? 1 : 0;
    }
    std::printf("%s: brick map, %" PRIu64 " bytes\n", file.c_str(), info.fileSize);
    std::printf("bounds      %.6g %.6g %.6g  to  %.6g %.6g %.6g\n", info.origin.x, info.origin.y, info.origin.z,
                hi.x, hi.y, hi.z);
    std::printf("geometry    %s\n", info.hasNormals ? "yes (per-voxel normals)" : "omitted");
    std::printf("maxerror    %g   radiusscale %g\n", info.maxError, info.radiusScale);
    std::printf("channels    %zu (%d floats per voxel)\n", info.channels.size(), info.stride);
    for (const Channel& c : info.channels) std::printf("  %-8s %s\n", ChannelTypeName(c.type), c.name.c_str());
    std::printf("levels      %d\n", info.levels);
    std::printf("%7s %10s %12s %12s\n", "level", "bricks", "voxels", "voxel size");
    for (int d = 0; d < info.levels; ++d)
      std::printf("%7d %10" PRIu64 " %12" PRIu64 " %12.5g\n", d, info.bricksPerLevel[d], info.voxelsPerLevel[d],
                  info.VoxelSize(d));
    std::printf("%7s %10" PRIu64 " %12" PRIu64 "\n", "total", bricks, voxels);
    return 0;
  });
}
