#include "renderer/reyes/pointocclusion.h"

#include <cmath>

#include "pointbased/gridshading.h"
#include "pointbased/pointbased.h"
#include "renderer/reyes/grid.h"
#include "renderer/reyes/hitsides.h"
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
Status ReadOptions(const std::vector<sl::NamedArg>& options, pointbased::PointBasedOptions& o, std::string& file,
                   float& maxVariation) {
  for (const sl::NamedArg& a : options) {
    const bool number = a.f && a.type != sl::BaseType::String;
    const float v = number ? a.f[0] : 0;
    if (a.name == "filename" && a.s) file = a.s[0];
    else if (a.name == "maxsolidangle" && number) o.maxSolidAngle = std::isfinite(v) ? std::max(v, 0.0f) : o.maxSolidAngle;
    else if (a.name == "coneangle" && number) o.coneAngle = v;
    else if (a.name == "maxdist" && number) o.maxDist = v;
    else if (a.name == "bias" && number) o.bias = v;
    else if (a.name == "maxvariation" && number) maxVariation = std::isfinite(v) ? v : 0;
    else if (a.name == "environmentcolor" && number && a.comps == 3) o.environment = Vec3(a.f[0], a.f[1], a.f[2]);
  }
  const Expected<HitSides> sides = ReadHitsides(options);
  if (!sides) return MakeError(sides.message());
  o.sides = *sides == HitSides::Front ? pointbased::Sides::Front
            : *sides == HitSides::Back ? pointbased::Sides::Back
                                       : pointbased::Sides::Both;
  return {};
}

}  // namespace

Status PointBasedService(const FrameShading& frame, const Grid* grid, const std::string& function, int n,
                         const uint8_t* mask, const std::vector<sl::NamedArg>& args,
                         const std::vector<sl::NamedArg>& options, float* out) {
  if (args.size() < 2 || !args[0].f || !args[1].f) return MakeError("expects P, N");
  pointbased::PointBasedOptions o;
  std::string file;
  float maxVariation = kDefaultMaxVariation;
  if (Status s = ReadOptions(options, o, file, maxVariation); !s.ok()) return s;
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
  std::vector<Vec3> wp(size_t(std::max(n, 0))), wn(wp.size());
  for (int i = 0; i < n; ++i) {
    if (mask && !mask[i]) continue;
    const float* p = P.f + size_t(i) * pStride;
    const float* nn = N.f + size_t(i) * nStride;
    wp[size_t(i)] = Vec3(worldFromCamera.Point(DVec3(p[0], p[1], p[2])));
    wn[size_t(i)] = Vec3(Xform::Normal(frame.cameraFromWorld, DVec3(nn[0], nn[1], nn[2])));
  }
  // A grid's points are interpolated between lookups where they agree.
  // Only where index neighbours are surface neighbours: a parametric
  // surface's nu x nv lattice. A polygon mesh's grid (two columns, its
  // faces stacked along v) and hit shading's (one row of unrelated hits)
  // are under 3 points one way, and looked up point by point.
  const bool onGrid = grid && grid->Size() == n && grid->nu >= 3 && grid->nv >= 3;
  std::vector<pointbased::PointBasedResult> results(wp.size());
  pointbased::PointBasedShader shader(o);
  pointbased::ShadeGrid(shader, *tree, wp.data(), wn.data(), mask, onGrid ? grid->nu : n, onGrid ? grid->nv : 1,
                        onGrid ? maxVariation : 0, results.data());
  for (int i = 0; i < n; ++i) {
    if (mask && !mask[i]) continue;
    const pointbased::PointBasedResult& r = results[size_t(i)];
    if (colour)
      for (int c = 0; c < 3; ++c) out[size_t(i) * 3 + size_t(c)] = r.indirect[c];
    else
      out[i] = r.occlusion;
  }
  return {};
}

}  // namespace shl::reyes
