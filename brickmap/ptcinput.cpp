#include "brickmap/ptcinput.h"

#include "ptc/ptcfile.h"

namespace shl {

namespace {
ChannelType FromPtc(PtcType t) {
  switch (t) {
    case PtcType::Float: return ChannelType::Float;
    case PtcType::Color: return ChannelType::Color;
    case PtcType::Point: return ChannelType::Point;
    case PtcType::Vector: return ChannelType::Vector;
    case PtcType::Normal: return ChannelType::Normal;
    case PtcType::Matrix: return ChannelType::Matrix;
  }
  return ChannelType::Float;
}
}  // namespace

Expected<PointSet> LoadPointSet(const std::string& path) {
  auto reader = PtcReader::Open(path);
  if (!reader) return Error{reader.message()};
  const PtcHeader& h = reader->header();
  PointSet s;
  s.name = path;
  for (const PtcVariable& v : h.variables) s.channels.push_back({v.name, FromPtc(v.type)});
  const int stride = s.Stride();
  std::vector<float> data(stride);
  float p[3], n[3], r;
  for (;;) {
    auto more = reader->ReadPoint(p, n, &r, data.data());
    if (!more) return Error{more.message()};
    if (!*more) break;
    s.positions.emplace_back(p[0], p[1], p[2]);
    s.normals.emplace_back(n[0], n[1], n[2]);
    s.radii.push_back(r);
    s.data.insert(s.data.end(), data.begin(), data.end());
  }
  return s;
}

}  // namespace shl
