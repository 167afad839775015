// Shading a grid: the surface shader (or the default surface) runs once over
// the whole grid through sl::Shader, its lights through sl::LightList, each
// shader with a ShadingHost that knows its own "shader" space.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "renderer/reyes/attributes.h"
#include "renderer/reyes/channels.h"
#include "renderer/reyes/grid.h"
#include "renderer/sl/vm.h"
#include "util/error.h"

namespace shl::reyes {

// What every grid of a frame shares (read-only while buckets render).
struct FrameShading {
  Xform cameraFromWorld;
  std::map<std::string, Xform> spaces;  // CoordinateSystem: camera from that space
  std::vector<Light> lights;
  std::shared_ptr<const sl::Program> defaultSurface;
  // --- hider: the output variables the displays ask for (grid.aov)
  AovLayout aovs;
};

// The renderer's side of the shading VM for one shader of one grid.
class Host : public sl::ShadingHost {
 public:
  Host(const FrameShading& frame, const Xform& cameraFromShader, sl::LightList* lights)
      : frame_(frame), cameraFromShader_(cameraFromShader), lights_(lights) {}
  bool SpaceToCurrent(const std::string& space, sl::Matrix16& m) override;
  Status Illuminance(const sl::IlluminanceQuery& q, std::vector<sl::LightSample>& lights) override;

 private:
  const FrameShading& frame_;
  Xform cameraFromShader_;
  sl::LightList* lights_;
};

// Runs the grid's surface shader with its lights; fills grid.Ci and grid.Oi.
Status ShadeGrid(Grid& grid, const FrameShading& frame);

// Binds RIB parameters (already in camera space) to a shader.
Status BindParams(sl::Shader& shader, const std::vector<BoundParam>& params);

}  // namespace shl::reyes
