#include "tools/shpass/envlight.h"

#include "pipeline/relight.h"
#include "ptc/ptccamera.h"
#include "shadeops/sh/envmap.h"
#include "shadeops/sh/projection.h"

namespace shl::shpass {

Expected<EnvironmentLighting> LightFromEnvironment(const PassFile& f, const Light& l) {
  LightSpec spec;
  spec.kind = l.source == Light::Source::LatLong ? LightSpec::Kind::Environment : LightSpec::Kind::Coefficients;
  spec.path = l.map;
  spec.rotationDegrees = l.rotation;
  spec.traceSun = l.traceSun;
  spec.sunConeDegrees = l.sunCone;
  auto layout = ParseLatLongLayout(l.layout);
  if (!layout) return layout.status();
  auto window = ParseShWindow(l.window);
  if (!window) return window.status();
  // The frame of RenderSH's coefficients: its camera, the scene's.
  const DMat4 worldToCamera =
      PtcCamera::LookAt(DVec3(f.lookFrom), DVec3(f.lookAt), DVec3(f.up), f.fov, f.width, f.height).worldToEye;
  auto basis = MakeRelightBasis({spec}, kBakeBands, Mat3(DMat3(worldToCamera)), l.mapUp == "y" ? MapUp::Y : MapUp::Z,
                                *layout, *window);
  if (!basis) return basis.status();
  EnvironmentLighting out;
  out.coefficients = basis->environment;
  for (const RelightBasis::TracedLight& t : basis->traced) {
    const std::vector<Vec3> towards = t.samples.empty() ? std::vector<Vec3>{t.direction} : t.samples;
    for (const Vec3& d : towards) out.sun.push_back({d, t.intensity / float(towards.size())});
  }
  return out;
}

}  // namespace shl::shpass
