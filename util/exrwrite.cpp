// The EXR module (util/exrwrite.h): its one exported symbol is the entry
// point; OpenEXR's exceptions stop here and become a Status.
#include "util/exrwrite.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <Imath/half.h>

#include <exception>

namespace shl {
namespace {

Status WriteExr(const std::string& path, const Image& image, const std::vector<std::string>& names, bool half) {
  if (names.size() != size_t(image.channels) || image.pixels.size() != size_t(image.width) * image.height * image.channels)
    return Error{path + ": EXR channels and names disagree"};
  try {
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
    // An output file's slices must be of its channels' type: half samples
    // are converted here (round to nearest even, as OpenImageIO does).
    std::vector<Imath::half> halves;
    if (half) halves.assign(image.pixels.begin(), image.pixels.end());
    char* pixels = half ? reinterpret_cast<char*>(halves.data())
                        : reinterpret_cast<char*>(const_cast<float*>(image.pixels.data()));
    const size_t sample = half ? sizeof(Imath::half) : sizeof(float);
    const size_t xStride = sample * size_t(image.channels), yStride = xStride * size_t(image.width);
    Imf::FrameBuffer frame;
    for (int c = 0; c < image.channels; ++c) {
      header.channels().insert(names[size_t(c)], Imf::Channel(type));
      frame.insert(names[size_t(c)], Imf::Slice(type, pixels + sample * size_t(c), xStride, yStride));
    }
    Imf::OutputFile file(path.c_str(), header, 1);
    file.setFrameBuffer(frame);
    file.writePixels(image.height);
  } catch (const std::exception& e) {
    return Error{path + ": cannot write EXR: " + e.what()};
  }
  return {};
}

}  // namespace
}  // namespace shl

extern "C" __attribute__((visibility("default"))) const shl::ExrModule* shl_exr_module_v1() {
  static const shl::ExrModule table = [] {
    shl::ExrModule t;
    t.writeExr = &shl::WriteExr;
    return t;
  }();
  return &table;
}
