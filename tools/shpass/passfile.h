// The pass description of shpass: a TOML file a person reads and edits,
// naming the scene (geometry archives, camera, lights), the output folder and
// file naming, and the passes with their parameters (docs/shpass.md).
// Parsing checks everything a run would trip over later: unknown keys and
// kinds, wrong types, missing files, inputs of the wrong kind, cycles.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "ptc/ptccamera.h"
#include "util/error.h"
#include "util/math.h"

namespace shl::shpass {

// What a pass does; each kind writes its own RIB (passrib.h).
enum class PassKind {
  RenderSH,        // shBake.sl: SH visibility into a point cloud
  BakeSHLighting,  // shRelight.sl per light: "unoccluded" into a point cloud
  MakeSH,          // brickmake of each light's cloud
  Final,           // the beauty pass: shLight.sl over each light's brick map
  AO,              // baseline: the lights darkened by ray-traced occlusion()
  ShadowMap,       // baseline: depth pass per light, MakeShadow, shadowspot
  PointAO,         // baseline: bake _area, then occlusion "pointbased"
  AreaLight,       // baseline: each light as an area light (AreaLightSource)
};
const char* PassKindName(PassKind kind);

struct Light {
  std::string name;
  bool distant = false;  // type "distant": parallel light from `from` towards `to`
  Vec3 from{0, 10, 0};
  Vec3 to{0, 0, 0};
  float intensity = 1;
  Vec3 color{1, 1, 1};
  float coneAngle = 30;  // degrees, half-angle of the spot cone
  float radius = 0.5f;   // of the disk an AreaLight pass makes of it

  // --- shpass3: SH light sources (type "latlong": a lat-long HDR map;
  // "sh": shenv/shfit coefficients). They light from every direction, so
  // BakeSHLighting dots each point's coefficients with the light's (the
  // colour channel "irradiance") instead of evaluating them at a direction,
  // and the final pass reads that channel with shEnvLight (envlight.h).
  enum class Source { Direction, LatLong, ShFile } source = Source::Direction;
  std::string map;             // the .exr/.hdr map or the .json coefficients (absolute)
  float rotation = 0;          // degrees about the map's up axis
  std::string layout = "thesis";  // lat-long layout, as shenv --layout: thesis | blender
  std::string mapUp = "z";     // the world's up axis the map's +z goes to: z | y
  std::string window = "none"; // against ringing: none | hanning | lanczos
  // latlong: the sun split off and ray traced in the final pass: Auto (the
  // default) when the map has a dominant light (kDominantLightShare of its
  // light in the brightest cone, pipeline/dominantlight.h), On always, Off never.
  enum class SunTrace { Auto, On, Off } traceSun = SunTrace::Auto;
  float sunCone = 3;           // degrees, half-angle of the sun region trace_sun takes out
  bool Environment() const { return source != Source::Direction; }
};

struct Pass {
  std::string name;
  PassKind kind = PassKind::RenderSH;
  std::vector<std::string> inputs;  // passes whose files this pass reads (input, after)
  float shadingRate = 1;
  int samples = 0;       // rays per point (0: the kind's default)
  float maxError = 0.004f;     // MakeSH: brickmake --maxerror
  float filterRadius = -1;     // Final: texture3d "filterradius" (negative: FinalFilterRadius's default)
  float bias = 0.01f;
  float maxDist = 1e30f;
  int mapSize = 1024;          // ShadowMap: depth map resolution
  std::string surface;         // beauty surface shader (default: the scene's)
  // --- shpass3: RenderSH's transfer: visibility V (the thesis; shLight
  // applies N.L) or V max(N.w, 0), whose dot with an environment's SH is the
  // shadowed irradiance (the default when every light is an SH source).
  bool diffuseTransfer = false;
  // --- shpass4: the beauty passes' image: an 8-bit TIFF (the default), or
  // with format = "exr" a float OpenEXR of the unclipped linear values, the
  // image a comparison against a reference needs (examples/bunny/quality).
  bool floatImage = false;
  // --- tables: PointAO's _area bake at RenderSH's shading rate (10), so
  // its cloud is the size of the SH bake's and the thesis' (4.02 MB on the
  // Hektor scene); at the beauty's rate 1 it held seven times the disks.
  float areaShadingRate = 10;
  std::string ImageExtension() const { return floatImage ? ".exr" : ".tif"; }
};

struct PassFile {
  std::string path;        // the file as given
  std::string baseDir;     // its folder: relative paths are resolved there
  std::string scene;       // $SCENE
  std::vector<std::string> geometry;  // world-block archives ($FRAME allowed)
  std::string outputDir;
  std::string naming = "$SCENE.$PASS.$FRAME";
  int firstFrame = 1, lastFrame = 1;
  int width = 640, height = 480;
  Vec3 lookFrom{0, 0, -10}, lookAt{0, 0, 0}, up{0, 1, 0};
  float fov = float(kDefaultFovDegrees);
  std::string surface = "matte";
  std::vector<Light> lights;
  std::vector<Pass> passes;  // in dependency order after Load

  const Pass* Find(const std::string& name) const;
  // Geometry archive i for a frame ($FRAME replaced by the frame number).
  std::string Geometry(size_t i, int frame) const;
  // Output file of a pass (per light when light is not empty) for a frame:
  // outputDir/naming with $SCENE, $PASS (".light" appended), $FRAME (4 digits) + ext.
  std::string Output(const std::string& pass, const std::string& light, int frame, const std::string& ext) const;
};

// Reads and checks a pass file; a problem is one message naming file:line:col.
Expected<PassFile> LoadPassFile(const std::string& path);

}  // namespace shl::shpass
