// Writes a sample point cloud for the tool tests: points on the unit sphere
// (golden-spiral), normals outward, an "occ" float, a "Cs" colour, a "dir"
// vector and 16 coeff_NN floats, seen by a camera at (0, 0, -4).
//   ptc_sample OUT [VERSION] [plain|gzip|other|truncated] [FIRST COUNT TOTAL]
// "other" writes only the occ channel; "truncated" cuts the last 10 bytes.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "ptc/ptccamera.h"
#include "ptc/ptcfile.h"

using namespace shl;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: ptc_sample OUT [VERSION] [gzip|plain] [FIRST COUNT TOTAL]\n");
    return 2;
  }
  const int version = argc > 2 ? std::atoi(argv[2]) : 0;
  const std::string mode = argc > 3 ? argv[3] : "plain";
  const bool gzip = mode == "gzip";
  const int total = argc > 6 ? std::atoi(argv[6]) : 4000;
  const int first = argc > 4 ? std::atoi(argv[4]) : 0;
  const int count = argc > 5 ? std::atoi(argv[5]) : total;

  PtcHeader h;
  bool ok = h.AddVariable(PtcType::Float, "occ").ok();
  if (mode != "other") ok = ok && h.AddVariable(PtcType::Color, "Cs").ok() && h.AddVariable(PtcType::Vector, "dir").ok();
  for (int i = 0; i < 16 && mode != "other"; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "coeff_%02d", i);
    ok = ok && h.AddVariable(PtcType::Float, name).ok();
  }
  if (!ok) return 1;
  PtcCamera::LookAt({0, 0, -4}, {0, 0, 0}, {0, 1, 0}, 40, 160, 120).ToHeader(h);
  auto w = PtcWriter::Create(argv[1], h, {version, gzip});
  if (!w) {
    std::fprintf(stderr, "%s\n", w.message().c_str());
    return 1;
  }
  const double golden = kPi * (3 - std::sqrt(5.0));
  const float radius = float(std::sqrt(4.0 / total) * 1.2);
  std::vector<float> d(23);
  for (int i = first; i < first + count && i < total; ++i) {
    const double z = 1 - 2 * (i + 0.5) / total, s = std::sqrt(1 - z * z), a = golden * i;
    const float n[3] = {float(s * std::cos(a)), float(s * std::sin(a)), float(z)};
    d[0] = 0.5f + 0.5f * n[1];
    for (int c = 0; c < 16 && mode != "other"; ++c) d[size_t(7 + c)] = float(std::cos(c * std::acos(n[2])) * (c % 2 ? n[0] : 1));
    if (mode != "other")
      for (int k = 0; k < 3; ++k) d[size_t(1 + k)] = 0.5f + 0.5f * n[k];
    if (mode != "other")
      for (int k = 0; k < 3; ++k) d[size_t(4 + k)] = n[k];
    if (!w->WritePoint(n, n, radius, d.data())) return 1;
  }
  Status s = w->Finish();
  if (!s) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return 1;
  }
  if (mode == "truncated") std::filesystem::resize_file(argv[1], std::filesystem::file_size(argv[1]) - 10);
  return 0;
}
