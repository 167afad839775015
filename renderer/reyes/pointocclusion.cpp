#include "renderer/reyes/pointocclusion.h"

#include <cmath>

#include "pointbased/pointbased.h"
#include "renderer/reyes/shading.h"

namespace shl::reyes {

bool AsksPointBased(const std::vector<sl::NamedArg>& options) {
  bool named = false;
  for (const sl::NamedArg& o : options) {
    if (o.name == "pointbased" && o.f && o.type != sl::BaseType::String) return o.f[0] != 0;
    // Aqsis' spelling: a "filename" alone asks for the point cloud (its
    // point-based GI examples never say "pointbased").
    if (o.name == "filename" && o.type == sl::BaseType::String && o.s && !o.s->empty()) named = true;
  }
  return named;
}

namespace {

// The call's options as pointbased/ takes them (uniform: the first value).
Status ReadOptions(const std::vector<sl::NamedArg>& options, pointbased::PointBasedOptions& o, std::string& file) {
  for (const sl::NamedArg& a : options) {
    const bool number = a.f && a.type != sl::BaseType::String;
    const float v = number ? a.f[0] : 0;
    if (a.name == "filename" && a.s) file = a.s[0];
    else if (a.name == "maxsolidangle" && number) o.maxSolidAngle = std::isfinite(v) ? std::max(v, 0.0f) : o.maxSolidAngle;
    else if (a.name == "coneangle" && number) o.coneAngle = v;
    else if (a.name == "maxdist" && number) o.maxDist = v;
    else if (a.name == "bias" && number) o.bias = v;
    else if (a.name == "environmentcolor" && number && a.comps == 3) o.environment = Vec3(a.f[0], a.f[1], a.f[2]);
    else if (a.name == "hitsides" && a.s) {
      const std::string& side = a.s[0];
      if (side == "front") o.sides = pointbased::Sides::Front;
      else if (side == "back") o.sides = pointbased::Sides::Back;
      else if (side == "both") o.sides = pointbased::Sides::Both;
      else return MakeError("\"hitsides\" \"" + side + "\" is not one of front, back, both");
    }
  }
  return {};
}

}  // namespace

Status PointBasedService(const FrameShading& frame, const std::string& function, int n, const uint8_t* mask,
                         const std::vector<sl::NamedArg>& args, const std::vector<sl::NamedArg>& options, float* out) {
  if (args.size() < 2 || !args[0].f || !args[1].f) return MakeError("expects P, N");
  pointbased::PointBasedOptions o;
  std::string file;
  if (Status s = ReadOptions(options, o, file); !s.ok()) return s;
  const bool colour = function == "indirectdiffuse";
  const int comps = colour ? 3 : 1;
  for (int i = 0; i < n; ++i)
    if (!mask || mask[i])
      for (int c = 0; c < comps; ++c) out[size_t(i) * size_t(comps) + size_t(c)] = 0;
  std::shared_ptr<const pointbased::SurfelTree> tree;
  if (file.empty()) {
    if (frame.warnings->First("pointbased-nofile"))
      Warning({}, function + "(\"pointbased\", 1) without a \"filename\": occlusion 0, no indirect light");
  } else {
    tree = pointbased::OpenSurfelCloud(file);
  }
  if (!tree) return {};
  // Camera ("current") space to the cloud's world space.
  const Xform worldFromCamera = frame.cameraFromWorld.Inverse();
  const sl::NamedArg &P = args[0], &N = args[1];
  const size_t pStride = P.varying ? 3 : 0, nStride = N.varying ? 3 : 0;
  pointbased::PointBasedShader shader(o);
  for (int i = 0; i < n; ++i) {
    if (mask && !mask[i]) continue;
    const float* p = P.f + size_t(i) * pStride;
    const float* nn = N.f + size_t(i) * nStride;
    const Vec3 wp(worldFromCamera.Point(DVec3(p[0], p[1], p[2])));
    const Vec3 wn(Xform::Normal(frame.cameraFromWorld, DVec3(nn[0], nn[1], nn[2])));
    const pointbased::PointBasedResult r = shader.Shade(*tree, wp, wn);
    if (colour)
      for (int c = 0; c < 3; ++c) out[size_t(i) * 3 + size_t(c)] = r.indirect[c];
    else
      out[i] = r.occlusion;
  }
  return {};
}

}  // namespace shl::reyes
