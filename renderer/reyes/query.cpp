// What shaders ask the renderer about its state: attribute(), option() and
// rendererinfo() (Host::Query), and the camera's screen, raster and NDC
// spaces for transform() and space casts.
#include "renderer/reyes/query.h"

#include <initializer_list>

namespace shl::reyes {
namespace {

bool Found(const QueryValue& v, std::vector<float>& f, std::vector<std::string>& s) {
  f = v.f, s = v.s;
  return true;
}

bool FromMap(const std::map<std::string, QueryValue>& m, const std::string& name, std::vector<float>& f,
             std::vector<std::string>& s) {
  auto it = m.find(name);
  return it != m.end() && Found(it->second, f, s);
}

}  // namespace

void StoreQueryValues(std::string_view request, const ri::ParamList& params, std::map<std::string, QueryValue>& out) {
  for (const ri::Param& p : params) {
    QueryValue v;
    v.f = p.floats;
    if (v.f.empty())
      for (int i : p.ints) v.f.push_back(float(i));
    v.s = p.strings;
    out[std::string(request) + ":" + p.name] = std::move(v);
  }
}

bool Host::Query(const std::string& function, const std::string& name, std::vector<float>& f,
                 std::vector<std::string>& s) {
  f.clear(), s.clear();
  auto floats = [&](std::initializer_list<float> v) {
    f = v;
    return true;
  };
  if (function == "attribute" && attributes_) {
    const Attributes& a = *attributes_;
    if (name == "ShadingRate") return floats({a.shadingRate});
    if (name == "Sides") return floats({float(a.sides)});
    if (name == "Matte") return floats({a.matte ? 1.f : 0.f});
    if (name == "displacementbound:sphere") return floats({a.displacementBound});
    if (name == "displacementbound:coordinatesystem") {
      s = {a.boundSpace};
      return true;
    }
    return FromMap(a.userAttributes, name, f, s);
  }
  if (function == "option") {
    const Options& o = frame_.options;
    if (name == "Format") return floats({float(o.xRes), float(o.yRes), o.pixelAspect});
    if (name == "FrameAspectRatio")
      return floats({o.frameAspect > 0 ? o.frameAspect : float(o.xRes) * o.pixelAspect / float(o.yRes)});
    if (name == "CropWindow") return floats({o.crop[0], o.crop[1], o.crop[2], o.crop[3]});
    if (name == "Shutter") return floats({o.shutter[0], o.shutter[1]});
    if (name == "Clipping") return floats({o.hither, o.yon});
    if (name == "PixelSamples") return floats({float(o.xSamples), float(o.ySamples)});
    return FromMap(o.userOptions, name, f, s);
  }
  return sl::ShadingHost::Query(function, name, f, s);
}

void AddCameraSpaces(const Camera& cam, std::map<std::string, Xform>& spaces) {
  // Camera to screen in the row-vector convention: x, y through the
  // projection, z to 0 at hither and 1 at yon (RenderMan's screen depth).
  const double n = cam.hither, far = cam.yon;
  Xform screenFromCamera;
  if (cam.perspective) {
    screenFromCamera(0, 0) = cam.focal, screenFromCamera(1, 1) = cam.focal;
    screenFromCamera(2, 2) = far / (far - n), screenFromCamera(3, 2) = -far * n / (far - n);
    screenFromCamera(2, 3) = 1, screenFromCamera(3, 3) = 0;
  } else {
    screenFromCamera(2, 2) = 1 / (far - n), screenFromCamera(3, 2) = -n / (far - n);
  }
  // Screen to raster: the screen window onto the full image, y down.
  const double* w = cam.screen;
  Xform rasterFromScreen = Xform::Scale(cam.xRes / (w[1] - w[0]), -cam.yRes / (w[3] - w[2]), 1);
  rasterFromScreen(3, 0) = -w[0] * cam.xRes / (w[1] - w[0]);
  rasterFromScreen(3, 1) = w[3] * cam.yRes / (w[3] - w[2]);
  const Xform ndcFromRaster = Xform::Scale(1.0 / cam.xRes, 1.0 / cam.yRes, 1);
  const Xform rasterFromCamera = screenFromCamera.Then(rasterFromScreen);
  spaces["screen"] = screenFromCamera.Inverse();
  spaces["raster"] = rasterFromCamera.Inverse();
  spaces["NDC"] = rasterFromCamera.Then(ndcFromRaster).Inverse();
}

}  // namespace shl::reyes
