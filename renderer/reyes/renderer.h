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

#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "renderer/reyes/attributes.h"
#include "renderer/reyes/display.h"
#include "renderer/reyes/options.h"
#include "renderer/reyes/primitive.h"
#include "renderer/reyes/quadric.h"
#include "renderer/reyes/shading.h"
#include "renderer/ri/target.h"
#include "renderer/sl/shaderlibrary.h"

namespace shl::reyes {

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
};

struct FrameReport {
  int frame = 0;
  std::vector<std::string> written;
  int64_t primitives = 0, grids = 0, micropolygons = 0, splits = 0, culled = 0;
  double renderSeconds = 0, writeSeconds = 0;  // wall time of the hider and of the display writes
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
  void GeneralPolygon(ri::Ints, const ri::ParamList&) override { Unsupported("GeneralPolygon"); }
  void PointsGeneralPolygons(ri::Ints, ri::Ints, ri::Ints, const ri::ParamList&) override {
    Unsupported("PointsGeneralPolygons");
  }
  void PatchMesh(std::string_view, int, std::string_view, int, std::string_view, const ri::ParamList&) override {
    Unsupported("PatchMesh");
  }
  void NuPatch(int, int, ri::Floats, float, float, int, int, ri::Floats, float, float, const ri::ParamList&) override {
    Unsupported("NuPatch");
  }
  void SubdivisionMesh(std::string_view, ri::Ints, ri::Ints, ri::Strings, ri::Ints, ri::Ints, ri::Floats,
                       const ri::ParamList&) override {
    Unsupported("SubdivisionMesh");
  }
  void Points(const ri::ParamList&) override { Unsupported("Points"); }
  void Curves(std::string_view, ri::Ints, std::string_view, const ri::ParamList&) override { Unsupported("Curves"); }
  void Blobby(int, ri::Ints, ri::Floats, ri::Strings, const ri::ParamList&) override { Unsupported("Blobby"); }
  void Displacement(std::string_view, const ri::ParamList&) override { Unsupported("Displacement"); }
  void Atmosphere(std::string_view, const ri::ParamList&) override { Unsupported("Atmosphere"); }
  void AreaLightSource(std::string_view, const ri::Handle&, const ri::ParamList&) override {
    Unsupported("AreaLightSource");
  }
  void MotionBegin(ri::Floats) override { Unsupported("MotionBegin"); }
  void DepthOfField(float, float, float) override { Unsupported("DepthOfField"); }
  void Imager(std::string_view, const ri::ParamList&) override { Unsupported("Imager"); }
  void MakeTexture(std::string_view, std::string_view, std::string_view, std::string_view, std::string_view, float,
                   float, const ri::ParamList&) override {
    Unsupported("MakeTexture");
  }
  void MakeShadow(std::string_view, std::string_view, const ri::ParamList&) override { Unsupported("MakeShadow"); }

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
  void Warn(const std::string& message);
  void Fail(const std::string& message);
  void RenderWorld();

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
};

}  // namespace shl::reyes
