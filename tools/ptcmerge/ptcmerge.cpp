// ptcmerge: concatenate point clouds with the same variables (the shards of
// one bake) into one file, streaming, after checking that the headers agree.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ptc/ptcfile.h"
#include "tools/common/toolmain.h"
#include "util/progress.h"

namespace {

using namespace shl;

std::string VariableList(const PtcHeader& h) {
  std::string s;
  for (const PtcVariable& v : h.variables) s += (s.empty() ? "" : ", ") + std::string(PtcTypeName(v.type)) + " " + v.name;
  return s.empty() ? "(none)" : s;
}

// The first camera field in which b differs from a, or empty.
std::string CameraDifference(const PtcHeader& a, const PtcHeader& b) {
  if (std::memcmp(a.world2eye.data(), b.world2eye.data(), sizeof a.world2eye) != 0) return "world2eye";
  if (std::memcmp(a.world2ndc.data(), b.world2ndc.data(), sizeof a.world2ndc) != 0) return "world2ndc";
  if (std::memcmp(a.format.data(), b.format.data(), sizeof a.format) != 0) return "format";
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  shl::Tool tool("ptcmerge", "Concatenate point clouds that have the same variables and camera");
  std::vector<std::string> inputs;
  std::string output;
  int version = 0;
  bool gzip = false, anyCamera = false;
  tool.app().add_option("inputs", inputs, "input point clouds")->required();
  tool.app().add_option("-o,--output", output, "merged point cloud to write")->required();
  tool.app().add_option("--ptc-version", version, "file version to write (0, 1 or 2)")->check(InRange(0, 2));
  tool.app().add_flag("--gzip", gzip, "gzip-compress the output");
  tool.app().add_flag("--any-camera", anyCamera,
                      "accept inputs whose world2eye/world2ndc/format differ (the first input's are kept)");
  return tool.Run(argc, argv, [&] {
    // Check every header before writing anything.
    std::vector<PtcHeader> headers;
    uint64_t total = 0;
    for (const std::string& in : inputs) {
      PtcReader r = Require(PtcReader::Open(in));
      const PtcHeader& h = r.header();
      if (!headers.empty()) {
        if (!h.SameVariables(headers[0]))
          throw ToolError(in + ": variables (" + VariableList(h) + ") differ from those of " + inputs[0] + " (" +
                          VariableList(headers[0]) + ")");
        const std::string diff = CameraDifference(headers[0], h);
        if (!diff.empty() && !anyCamera)
          throw ToolError(in + ": " + diff + " differs from that of " + inputs[0] +
                          " (use --any-camera to merge anyway)");
      }
      total += h.numPoints;
      headers.push_back(h);
    }
    PtcWriter w = Require(PtcWriter::Create(output, headers[0], {version, gzip}));
    // Records are copied verbatim, so merged shards are bit-identical to the
    // points of a single-file bake (normals are not re-packed).
    std::vector<uint8_t> record(PtcRecordBytes(headers[0].datasize));
    ProgressBar bar("ptcmerge", total, tool.quiet() ? ProgressBar::Mode::Never : ProgressBar::Mode::Auto);
    for (const std::string& in : inputs) {
      PtcReader r = Require(PtcReader::Open(in));
      for (;;) {
        const bool more = Require(r.ReadRecord(record.data()));
        if (!more) break;
        Require(w.WriteRecord(record.data()));
        bar.Update();
      }
    }
    Require(w.Finish());
    bar.Done();
    tool.Summary("ptcmerge: wrote %llu points from %zu files to %s\n",
                 static_cast<unsigned long long>(w.pointsWritten()), inputs.size(), output.c_str());
    return 0;
  });
}
