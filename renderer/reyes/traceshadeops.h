// The shading functions that trace and return a colour: trace(),
// transmission(), shadow("raytrace", ...) and ray-traced indirectdiffuse()
// (occlusion() and gather() are in raytracing.h). Each answers every active
// point of a grid; rays are traced as Embree streams over the grid.
// docs/render.md gives the options and results.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "renderer/reyes/grid.h"
#include "renderer/reyes/raytracing.h"
#include "renderer/reyes/shading.h"
#include "renderer/sl/vm.h"
#include "util/error.h"

namespace shl::reyes {

// True when a shader of the frame may call shadow("raytrace", ...): it calls
// shadow() and "raytrace" is one of its string constants or bound string
// parameters (a light's "shadowname"). FrameTraces does not see these.
bool FrameTracesShadows(const std::vector<std::unique_ptr<Primitive>>& prims, const std::vector<Light>& lights);

// Where a tracing call runs: the frame's ray scene and shading, the grid
// (for the default bias and the rays' seeds), its active points.
struct TraceCall {
  const RayScene& rays;
  const FrameShading& frame;
  const Grid* grid = nullptr;
  int n = 0;
  const uint8_t* mask = nullptr;
  bool Active(int i) const { return !mask || mask[i]; }
};

// trace(P, R): the Ci of the surface the ray from P along R hits (its own
// surface shader at the hit), black on a miss. 3 floats per point to out.
Status TraceColor(const TraceCall& c, const std::vector<sl::NamedArg>& args, const std::vector<sl::NamedArg>& options,
                  float* out);

// transmission(Psrc, Pdst): the light that passes from Psrc to Pdst, the
// product of (1 - Opacity) of every surface in between (per channel).
Status TraceTransmission(const TraceCall& c, const std::vector<sl::NamedArg>& args,
                         const std::vector<sl::NamedArg>& options, float* out);

// The per-channel transmittance of each ray of batch (transmission rays)
// over [tnear, tfar]: the product of (1 - opacity) of the surfaces it
// crosses, their opacities as transmission() takes them (the hit shaders'
// Oi or the Opacity attribute, Attribute "shade" "transmissionhitmode").
Status TransmittanceAlong(const TraceCall& c, const std::vector<Ray>& batch, uint64_t seed, std::vector<Vec3>& T);

// shadow("raytrace", Ps, ...) in a light shader: 1 - transmission from Ps
// to the light (at Ps - L; option "__L" carries the light shader's L), per
// channel (3 floats per point).
Status TraceShadow(const TraceCall& c, const std::vector<sl::NamedArg>& args, const std::vector<sl::NamedArg>& options,
                   float* out);

// --- raykinds: the colours of an environment map (any map environment()
// reads) in the directions dirs (current space), turned into `space`
// ("world", "current"/"camera" or a named space) first; 3 floats each.
Status EnvironmentColors(const FrameShading& frame, const std::string& map, const std::string& space,
                         const std::vector<Vec3>& dirs, std::vector<float>& colors);

// indirectdiffuse(P, N, samples): the mean over cosine-weighted rays of the
// hit surfaces' Ci, and of the environment (map or colour) for misses.
Status TraceIndirectDiffuse(const TraceCall& c, const std::vector<sl::NamedArg>& args,
                            const std::vector<sl::NamedArg>& options, float* out);

}  // namespace shl::reyes
