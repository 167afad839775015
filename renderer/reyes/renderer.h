// reyes::Renderer: the RiTarget the RIB parser drives. It keeps the option,
// attribute and transform stacks, binds shaders through sl::ShaderLibrary,
// collects the frame's primitives in camera space and, at WorldEnd, renders
// them (hider.h) and writes the displays (display.h).
//
//   reyes::Renderer r(config);
//   ri::Frontend fe(r);
//   fe.ParseFile("scene.rib", {});
//   fe.Finish();
//   if (!r.Result()) ... r.Result().message()
#pragma once

#include <chrono>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "renderer/reyes/attributes.h"
#include "renderer/reyes/display.h"
#include "renderer/reyes/frames.h"
#include "renderer/reyes/options.h"
#include "renderer/reyes/primitive.h"
#include "renderer/reyes/quadric.h"
#include "renderer/reyes/shading.h"
#include "renderer/ri/target.h"
#include "renderer/sl/shaderlibrary.h"

namespace shl::reyes {

struct ProceduralCall;  // --- lazyproc (procedural.h)
class ProceduralPrimitive;

struct RendererConfig {
  // Directory of the RIB (framebuffer displays and the first shader search
  // directory); "" = the working directory.
  std::string ribDir;
  // What "@" means in Option "searchpath" "shader": the standard shaders.
  std::string standardShaderPath;
  // Overrides of the command line (0 / empty: the file's values).
  int xRes = 0, yRes = 0;
  bool cropSet = false;
  float crop[4] = {0, 1, 0, 1};
  std::string displayOverride;  // the primary display goes to this file
  // Asked at WorldEnd: false skips the frame (the RIB had errors, and an
  // image of a misread scene must not be written).
  std::function<bool()> frameAllowed;
  // --- cli: frames to render, option overrides, progress of a frame's
  // buckets ((0, total) first, then (1, total) per bucket, from workers).
  FrameSelection frames;
  std::vector<OptionOverride> optionOverrides;
  std::function<void(int frame, int64_t done, int64_t total)> progress;
  // --- perf: a sandboxed renderer (the fuzz harness renders untrusted RIB):
  // it writes no file and runs no program (displays, Make*, bake3d files and
  // Procedural are skipped), and bounds the work of a frame: PixelSamples at
  // most maxPixelSamples per axis, ShadingRate at least minShadingRate.
  bool sandboxed = false;
  int maxPixelSamples = 0;   // 0: the renderer's own limit (64)
  float minShadingRate = 0;  // 0: the renderer's own floor (0.01)
  // --- farm: relative display file names are written under this folder
  // (a tile of a farm render writes its files apart from the others').
  std::string outputDir;
  bool exrFullFloat = false;  // EXR displays as float, never half (farm tiles)
};

struct FrameReport {
  int frame = 0;
  std::vector<std::string> written;
  int64_t primitives = 0, grids = 0, micropolygons = 0, splits = 0, culled = 0;
  double renderSeconds = 0, writeSeconds = 0;  // wall time of the hider and of the display writes
  FrameStats stats;  // --- cli: the rest of the end-of-frame statistics
  int64_t occluded = 0;  // --- hider: grids not diced or shaded, hidden behind opaque samples
};

class Renderer : public ri::RiTarget {
 public:
  explicit Renderer(RendererConfig config);
  ~Renderer() override;

  // The first failure (a frame that could not be produced), ok otherwise.
  const Status& Result() const { return result_; }
  const std::vector<FrameReport>& Frames() const { return frames_; }

  void FrameBegin(int frame) override;
  void FrameEnd() override;
  void WorldBegin() override;
  void WorldEnd() override;
  void AttributeBegin() override;
  void AttributeEnd() override;
  void TransformBegin() override;
  void TransformEnd() override;

  void Format(int xResolution, int yResolution, float pixelAspectRatio) override;
  void FrameAspectRatio(float aspect) override;
  void ScreenWindow(float left, float right, float bottom, float top) override;
  void CropWindow(float xMin, float xMax, float yMin, float yMax) override;
  void Projection(std::string_view name, const ri::ParamList& params) override;
  void Clipping(float hither, float yon) override;
  void PixelSamples(float xSamples, float ySamples) override;
  void PixelFilter(std::string_view filter, float xWidth, float yWidth) override;
  void Exposure(float gain, float gamma) override;
  void Quantize(std::string_view type, int one, int min, int max, float ditherAmplitude) override;
  void Display(std::string_view name, std::string_view type, std::string_view mode,
               const ri::ParamList& params) override;
  void Hider(std::string_view type, const ri::ParamList& params) override;
  void DisplayChannel(std::string_view channel, const ri::ParamList& params) override;
  void ClippingPlane(float x, float y, float z, float nx, float ny, float nz) override;
  void Option(std::string_view name, const ri::ParamList& params) override;

  void Color(ri::Floats color) override;
  void Opacity(ri::Floats opacity) override;
  void TextureCoordinates(float s1, float t1, float s2, float t2, float s3, float t3, float s4, float t4) override;
  void LightSource(std::string_view name, const ri::Handle& handle, const ri::ParamList& params) override;
  void Illuminate(const ri::Handle& light, int onOff) override;
  void Surface(std::string_view name, const ri::ParamList& params) override;
  void ShadingRate(float size) override;
  void ShadingInterpolation(std::string_view type) override;
  void Matte(int onOff) override;
  void Orientation(std::string_view orientation) override;
  void ReverseOrientation() override;
  void Sides(int sides) override;

  void Identity() override;
  void Transform(const ri::Matrix& transform) override;
  void ConcatTransform(const ri::Matrix& transform) override;
  void Perspective(float fov) override;
  void Translate(float dx, float dy, float dz) override;
  void Rotate(float angle, float dx, float dy, float dz) override;
  void Scale(float sx, float sy, float sz) override;
  void CoordinateSystem(std::string_view space) override;
  void CoordSysTransform(std::string_view space) override;

  void Sphere(float radius, float zMin, float zMax, float thetaMax, const ri::ParamList& params) override;
  void Cone(float height, float radius, float thetaMax, const ri::ParamList& params) override;
  void Cylinder(float radius, float zMin, float zMax, float thetaMax, const ri::ParamList& params) override;
  void Hyperboloid(float x1, float y1, float z1, float x2, float y2, float z2, float thetaMax,
                   const ri::ParamList& params) override;
  void Paraboloid(float rMax, float zMin, float zMax, float thetaMax, const ri::ParamList& params) override;
  void Disk(float height, float radius, float thetaMax, const ri::ParamList& params) override;
  void Torus(float majorRadius, float minorRadius, float phiMin, float phiMax, float thetaMax,
             const ri::ParamList& params) override;
  void Polygon(const ri::ParamList& params) override;
  void PointsPolygons(ri::Ints nVertices, ri::Ints vertices, const ri::ParamList& params) override;
  void Patch(std::string_view type, const ri::ParamList& params) override;

  // --- compat: object instancing (object.cpp) and procedurals (procedural.cpp)
  void ObjectBegin(const ri::Handle& handle) override;
  void ObjectEnd() override;
  void ObjectInstance(const ri::Handle& handle) override;
  bool Intercept(const ri::RiRequest& request) override;
  void Procedural(std::string_view subdivFunc, ri::Strings args, const ri::Bound& bound) override;

  // Requests this renderer does not implement yet: one warning each.
  // --- geom: general polygons, Basis, bicubic patches, NuPatch
  void GeneralPolygon(ri::Ints nVertices, const ri::ParamList& params) override;
  void PointsGeneralPolygons(ri::Ints nLoops, ri::Ints nVertices, ri::Ints vertices,
                             const ri::ParamList& params) override;
  void Basis(const ri::Basis& uBasis, int uStep, const ri::Basis& vBasis, int vStep) override;
  void PatchMesh(std::string_view type, int nu, std::string_view uWrap, int nv, std::string_view vWrap,
                 const ri::ParamList& params) override;
  void NuPatch(int nu, int uOrder, ri::Floats uKnot, float uMin, float uMax, int nv, int vOrder, ri::Floats vKnot,
               float vMin, float vMax, const ri::ParamList& params) override;
  void TrimCurve(ri::Ints nCurves, ri::Ints order, ri::Floats knot, ri::Floats min, ri::Floats max, ri::Ints n,
                 ri::Floats u, ri::Floats v, ri::Floats w) override;
  // --- end geom
  void SubdivisionMesh(std::string_view scheme, ri::Ints nVertices, ri::Ints vertices, ri::Strings tags,
                       ri::Ints nArgs, ri::Ints intArgs, ri::Floats floatArgs, const ri::ParamList& params) override;
  void Points(const ri::ParamList& params) override;
  void Curves(std::string_view type, ri::Ints nVertices, std::string_view wrap, const ri::ParamList& params) override;
  void Blobby(int nLeaf, ri::Ints code, ri::Floats floats, ri::Strings strings, const ri::ParamList& params) override;
  // --- shade: displacement, volumes, area lights, imager, Attribute (renderer.cpp)
  void Displacement(std::string_view name, const ri::ParamList& params) override;
  void Atmosphere(std::string_view name, const ri::ParamList& params) override;
  void Interior(std::string_view name, const ri::ParamList& params) override;
  void Exterior(std::string_view name, const ri::ParamList& params) override;
  void AreaLightSource(std::string_view name, const ri::Handle& handle, const ri::ParamList& params) override;
  void Imager(std::string_view name, const ri::ParamList& params) override;
  // --- layers: shader groups (shaderlayers.cpp)
  void ShaderGroupBegin() override;
  void ShaderLayer(std::string_view type, std::string_view name, std::string_view layerName,
                   const ri::ParamList& params) override;
  void ConnectShaderLayers(std::string_view type, std::string_view layer1, std::string_view variable1,
                           std::string_view layer2, std::string_view variable2) override;
  void ShaderGroupEnd() override;
  void Attribute(std::string_view name, const ri::ParamList& params) override;
  void MotionBegin(ri::Floats times) override;
  void MotionEnd() override;
  void DepthOfField(float fStop, float focalLength, float focalDistance) override;
  void Shutter(float open, float close) override;
  // texture: maketextures.cpp
  void MakeTexture(std::string_view picture, std::string_view texture, std::string_view sWrap, std::string_view tWrap,
                   std::string_view filter, float sWidth, float tWidth, const ri::ParamList& params) override;
  void MakeLatLongEnvironment(std::string_view picture, std::string_view texture, std::string_view filter,
                              float sWidth, float tWidth, const ri::ParamList& params) override;
  void MakeCubeFaceEnvironment(std::string_view px, std::string_view nx, std::string_view py, std::string_view ny,
                               std::string_view pz, std::string_view nz, std::string_view texture, float fov,
                               std::string_view filter, float sWidth, float tWidth,
                               const ri::ParamList& params) override;
  void MakeShadow(std::string_view picture, std::string_view texture, const ri::ParamList& params) override;

 private:
  struct State;
  Attributes& MutableAttributes();
  std::shared_ptr<const Attributes> SharedAttributes();
  void AddPrimitive(std::unique_ptr<Primitive> p);
  void AddQuadric(QuadricKind kind, std::initializer_list<double> args, float thetaMaxDegrees,
                  const ri::ParamList& params);
  std::shared_ptr<const sl::Program> LoadShader(std::string_view name, std::string_view request);
  bool BindShader(std::string_view name, std::string_view request, const ri::ParamList& params,
                  ShaderBinding& out);
  void Unsupported(const char* request);
  // --- subdiv: primitives built in camera space (discs, ribbons)
  void AddSurfaces(std::vector<std::unique_ptr<ParametricSurface>>& surfaces, const std::vector<std::string>& warnings);
  void Warn(const std::string& message);
  void Fail(const std::string& message);
  void RenderWorld();
  // --- geom: helpers
  void AddPolygonPatches(const char* request, ri::Ints nLoops, ri::Ints nVertices, ri::Ints vertices,
                         const ri::ParamList& params);
  // --- end geom
  // --- shade: a shader of the given type bound for Displacement, Atmosphere,
  // Interior, Exterior or Imager (null, with a warning, when it cannot be).
  std::shared_ptr<const ShaderBinding> BindOfType(std::string_view name, std::string_view request,
                                                  const ri::ParamList& params, const char* type);
  void AddLight(std::string_view name, const ri::Handle& handle, const ri::ParamList& params, bool area);

  // --- texture: the Make* requests (maketextures.cpp)
  void ReportMade(const char* request, const Status& made, const ri::ParamList& params);
  // --- hider: display channels (false: the display is ignored), the frame's output variables
  bool ParseDisplayChannels(DisplaySpec& d);
  bool ParseDisplayFilter(const ri::ParamList& params, DisplaySpec& d, const char* request = "Display");
  AovLayout FrameAovs(const std::vector<DisplayTarget>& displays);
  // --- hider: a transform request inside a motion block (true: taken as one of its times)
  bool MotionTransform(const Xform& local, bool replace);
  std::shared_ptr<const MotionKeys> BaseMotion() const;

  // --- compat: object instancing and procedurals
  struct ObjectDefinition {
    std::vector<std::pair<ri::RiRequest, SourceLocation>> requests;
  };
  void Instance(const ObjectDefinition& object);
  void RunProgram(std::string_view program, std::string_view data, const ri::Bound& bound);
  double RasterArea(const ri::Bound& bound);
  std::map<std::string, std::shared_ptr<const ObjectDefinition>> objects_;
  std::shared_ptr<ObjectDefinition> recording_;  // inside ObjectBegin/ObjectEnd
  std::string recordingHandle_;
  int recordingDepth_ = 0;  // ObjectBegin blocks open inside the one recorded
  int expansionDepth_ = 0;  // instances and procedurals being expanded

  RendererConfig config_;
  std::unique_ptr<State> st_;
  Status result_;
  std::vector<FrameReport> frames_;

  // --- cli: frame selection, option overrides, statistics
 public:
  // Frames that --frames left out.
  int SkippedFrames() const { return skippedFrames_; }

 private:
  bool FrameSkipped() const;
  // Overrides of the search paths are applied when the renderer starts and
  // again after each `Option "searchpath"` of the file (shaders named before
  // WorldBegin, an Imager's, are found with them); the others at every
  // WorldBegin. Re-applying a path at WorldBegin would repeat its "&".
  enum class Overrides { SearchPaths, AllButSearchPaths };
  void ApplyOptionOverrides(Overrides which);
  bool applyingOverrides_ = false;
  bool startShaderGroup_ = false;  // --- layers: the next ShaderLayer begins a group
  bool inFrameBlock_ = false;
  int skippedFrames_ = 0;
  int endOfFrame_ = 0;  // Option "statistics" "endofframe"
  int frameEndOfFrame_ = 0;  // saved at FrameBegin
  std::chrono::steady_clock::time_point parseStart_ = std::chrono::steady_clock::now();

  // --- perf: requests a sandboxed renderer skips (true, with a warning)
  bool SandboxRefuses(const char* request);

  // --- features: Perspective as the camera's projection, Attribute "cull",
  // Blobby (blobby.cpp), DisplayChannel parameters (display.cpp)
  void CameraPerspective(float fov);
  void CullAttribute(const ri::ParamList& params);
  bool ParseChannelParams(const ri::ParamList& params, ChannelDecl& d);

  // --- visinst: the outermost ObjectInstance being expanded; its primitives
  // are traced as one Embree instance of their object (rayinstances.h)
  std::shared_ptr<const RayInstance> rayInstance_;
  // A RayInstance of object at the current transformation.
  std::shared_ptr<const RayInstance> NewRayInstance(std::shared_ptr<const void> object) const;

  // --- lazyproc: procedurals run when their bound first reaches a bucket
  // (procedural.cpp): a placeholder primitive per request, run in the
  // state it recorded, one at a time, by the first bucket that needs it.
  void AddProcedural(ProceduralCall call);
  void ExpandHere(const ProceduralCall& call);
  std::vector<std::unique_ptr<Primitive>> ExpandLazily(const ProceduralPrimitive& placeholder);
  // (subdivide and data: RtProcSubdivFunc and RtPointer of renderer/ri/ri.h)
  void SubdivideThroughCApi(ri::Frontend& fe, const std::shared_ptr<void>& library, void (*subdivide)(void*, float),
                            void* data, double detail);
  void PrepareProcedurals();
  bool RefusedWhileRendering(const ri::RiRequest& request);
  std::vector<std::string> ProceduralSearchPath() const;
  // The renderer's state a lazy expansion swaps with the request's (renderer.cpp).
  struct ExpansionState {
    std::vector<Attributes> attributes;
    std::vector<Xform> transforms;
    std::vector<std::shared_ptr<const MotionKeys>> motion;
    std::shared_ptr<const Attributes> shared;
  };
  void SwapExpansionState(ExpansionState& s);
  std::vector<std::unique_ptr<Primitive>>& FramePrimitives();
  // Where new primitives go: the frame's list, or what a lazy expansion
  // makes (the hider walks the frame's list meanwhile).
  std::vector<std::unique_ptr<Primitive>>& NewPrimitives();
  std::vector<std::unique_ptr<Primitive>>* expansionSink_ = nullptr;
  const FrameShading& CurrentShading() const;
  const Options& CurrentOptions() const;
  bool InMotionBlock() const;
  std::mutex expansionMutex_;
  bool expandingWhileRendering_ = false;
  ri::Frontend* frameSource_ = nullptr;  // delivers the frame being rendered
  // --- compat: Geometry "teapot" (the built-in Utah teapot of PRMan, BMRT
  // and Aqsis): Newell's 32 Bezier patches (teapot.h); any other name is
  // one warning and draws nothing
 public:
  void Geometry(std::string_view type, const ri::ParamList& params) override;
  // --- mblur2: GeometricApproximation "motionfactor" / "focusfactor"
  // (attributes.h); "flatness" is accepted and has no effect.
  void GeometricApproximation(std::string_view type, float value) override;

  // --- sweep: level of detail (levelofdetail.cpp)
  void Detail(const ri::Bound& bound) override;
  void DetailRange(float minVisible, float lowerTransition, float upperTransition, float maxVisible) override;
  void RelativeDetail(float relativeDetail) override;

 private:
  // Whether the current Detail and DetailRange let primitives through
  // (false: another range's representation is drawn instead).
  bool DetailVisible() const;

  // --- cracks: SolidBegin/SolidEnd (csg.h): the open solids, innermost
  // last, each with the solid leaf of the attributes it replaced.
 public:
  void SolidBegin(std::string_view operation) override;
  void SolidEnd() override;

 private:
  struct OpenSolid {
    std::shared_ptr<struct CsgNode> node;
    std::shared_ptr<const struct CsgNode> savedLeaf;
  };
  std::vector<OpenSolid> openSolids_;
};

}  // namespace shl::reyes
