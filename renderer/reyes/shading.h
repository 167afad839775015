// Shading a grid: the surface shader (or the default surface) runs once over
// the whole grid through sl::Shader, its lights through sl::LightList, each
// shader with a ShadingHost that knows its own "shader" space.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "renderer/reyes/attributes.h"
#include "renderer/reyes/channels.h"
#include "renderer/reyes/grid.h"
#include "renderer/reyes/lightuse.h"
#include "renderer/reyes/options.h"
#include "renderer/reyes/shaderpool.h"
#include "renderer/sl/vm.h"
#include "util/error.h"

namespace shl::reyes {

class RayScene;
class AreaLightSurface;

// --- shade: warnings given once per frame from any thread (a displacement
// beyond its bound, a missing plugin).
class OnceWarnings {
 public:
  // True the first time key is seen.
  bool First(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    return seen_.insert(key).second;
  }

 private:
  std::mutex mutex_;
  std::set<std::string> seen_;
};

// What every grid of a frame shares (read-only while buckets render).
struct FrameShading {
  Xform cameraFromWorld;
  std::map<std::string, Xform> spaces;  // CoordinateSystem: camera from that space
  std::vector<Light> lights;
  std::shared_ptr<const sl::Program> defaultSurface;

  // --- shade: what option() reads, the plugin host for DSO shadeops
  Options options;  // the frame's options as rendered (overrides applied)
  shadeop::PluginHost* plugins = nullptr;  // null: plugin calls fail
  std::shared_ptr<OnceWarnings> warnings = std::make_shared<OnceWarnings>();
  // --- hider: the output variables the displays ask for (grid.aov)
  AovLayout aovs;
  // --- ray: the frame's ray-tracing scene (raytracing.h); null when no shader traces
  std::shared_ptr<const RayScene> rays;
  // --- area: each area light's surface (arealight.h), by light index; null for other lights
  std::vector<std::shared_ptr<const AreaLightSurface>> areaLights;
  // --- writers: shader instances reused across the frame's grids (shaderpool.h)
  std::shared_ptr<ShaderPool> shaderPool = std::make_shared<ShaderPool>();
  // --- lights: which surfaces' Oi needs their lights (lightuse.h)
  std::shared_ptr<OpacityLightUse> opacityLightUse = std::make_shared<OpacityLightUse>();
};

// The renderer's side of the shading VM for one shader of one grid.
class Host : public sl::ShadingHost {
 public:
  Host(const FrameShading& frame, const Xform& cameraFromShader, sl::LightList* lights)
      : frame_(frame), cameraFromShader_(cameraFromShader), lights_(lights) {}
  bool SpaceToCurrent(const std::string& space, sl::Matrix16& m) override;
  Status Illuminance(const sl::IlluminanceQuery& q, std::vector<sl::LightSample>& lights) override;
  // attribute() of the grid's attributes, option() of the frame, rendererinfo() (query.cpp).
  bool Query(const std::string& function, const std::string& name, std::vector<float>& f,
             std::vector<std::string>& s) override;
  void SetAttributes(const Attributes* a) { attributes_ = a; }
  // --- ray: gather(), occlusion() through frame.rays; the grid gives the rays' default bias
  Status Gather(const sl::GatherQuery& q, uint8_t* hit) override;
  // --- gatherspeed: whole gather loops traced in chunks of samples (raytracing.h)
  bool CanGatherBatch(const sl::GatherQuery& q) override;
  Status GatherBatch(const sl::GatherQuery& q, int first, int count, sl::GatherSamples& out) override;
  Status Service(const std::string& function, int n, const uint8_t* mask, const std::vector<sl::NamedArg>& args,
                 std::vector<sl::NamedArg>& options, float* out) override;
  void SetGrid(const Grid* g) { grid_ = g; }
  // --- rendersh: a grid of mesh vertices' micropolygons (meshvertices.h)
  const std::vector<int>* Micropolygons() override;

 private:
  const Grid* grid_ = nullptr;
  const Attributes* attributes_ = nullptr;
  const FrameShading& frame_;
  Xform cameraFromShader_;
  sl::LightList* lights_;
};

// Runs the grid's displacement shader (moving P, recomputing N and Ng), its
// surface shader with its lights and its atmosphere; fills grid.Ci and grid.Oi.
// grid.aov gets the output variables of `outputs` (null: the displays', frame.aovs).
// --- lights: with opacityOnly the caller reads grid.Oi alone (a transmission
// hit): the lights are not run when the surface's Oi cannot depend on them
// (lightuse.h), and Ci is then the unlit surface's.
Status ShadeGrid(Grid& grid, const FrameShading& frame, const AovLayout* outputs = nullptr, bool opacityOnly = false);

// --- area: only the displacement shader of the grid (if any): P, N and Ng
// moved as ShadeGrid moves them (for tracing displaced geometry).
Status DisplaceGrid(Grid& grid, const FrameShading& frame);

// Binds RIB parameters (already in camera space) to a shader.
Status BindParams(sl::Shader& shader, const std::vector<BoundParam>& params);

}  // namespace shl::reyes
