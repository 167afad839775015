#include "renderer/reyes/imager.h"

#include <algorithm>

namespace shl::reyes {

Status RunImager(const ShaderBinding& imager, const FrameShading& frame, FrameImage& img) {
  // Rows per grid: a few thousand pixels keep the VM's registers small.
  const int band = std::max(1, 4096 / std::max(1, img.width));
  Host host(frame, imager.cameraFromShader, nullptr);
  std::vector<float> P, Ci, Oi, alpha;
  for (int y0 = 0; y0 < img.height; y0 += band) {
    const int rows = std::min(band, img.height - y0), n = rows * img.width;
    P.resize(size_t(n) * 3), Ci.resize(size_t(n) * 3), Oi.resize(size_t(n) * 3), alpha.resize(size_t(n));
    for (int j = 0; j < rows; ++j)
      for (int i = 0; i < img.width; ++i) {
        const size_t k = size_t(j) * img.width + i;
        const float* px = &img.rgba[(size_t(y0 + j) * img.width + i) * 4];
        P[k * 3] = float(img.xOrigin + i) + 0.5f, P[k * 3 + 1] = float(img.yOrigin + y0 + j) + 0.5f, P[k * 3 + 2] = 0;
        for (int c = 0; c < 3; ++c) Ci[k * 3 + c] = px[c], Oi[k * 3 + c] = px[3];
        alpha[k] = px[3];
      }
    sl::Shader sh(imager.program);
    sh.SetGrid(n, img.width, rows);
    sh.SetHost(&host);
    if (Status s = BindParams(sh, imager.params); !s.ok()) return s;
    for (auto [name, values] : {std::pair{"P", &P}, {"Ci", &Ci}, {"Oi", &Oi}, {"alpha", &alpha}})
      if (Status s = sh.SetGlobal(name, values->data(), true); !s.ok()) return s;
    if (Status s = sh.Run(); !s.ok()) return s;
    int comps = 0, alphaComps = 0;
    bool varying = false, alphaVarying = false;
    const float* ci = sh.Value("Ci", &comps, &varying);
    const float* a = sh.Value("alpha", &alphaComps, &alphaVarying);
    for (int j = 0; j < rows; ++j)
      for (int i = 0; i < img.width; ++i) {
        const size_t k = size_t(j) * img.width + i;
        float* px = &img.rgba[(size_t(y0 + j) * img.width + i) * 4];
        if (ci && comps == 3)
          for (int c = 0; c < 3; ++c) px[c] = ci[(varying ? k * 3 : 0) + c];
        if (a && alphaComps == 1) px[3] = a[alphaVarying ? k : 0];
      }
  }
  return {};
}

}  // namespace shl::reyes
