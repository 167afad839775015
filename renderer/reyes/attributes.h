// The graphics state a primitive carries: shaders bound with their
// parameters (already in camera space), colour, opacity, shading rate, sides.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "renderer/reyes/xform.h"
#include "renderer/sl/program.h"

namespace shl::reyes {

struct TrimLoops;  // nupatch.h
class Primitive;

// One shader parameter from the RIB: floats (point/vector/normal values
// already transformed to camera space) or a string.
struct BoundParam {
  std::string name;
  std::vector<float> floats;
  std::vector<std::string> strings;
  int count = 1;  // elements (array length)
};

// A shader with its parameters and its "shader" space, as Surface or
// LightSource bound it.
struct ShaderBinding {
  std::shared_ptr<const sl::Program> program;
  std::vector<BoundParam> params;
  Xform cameraFromShader;
};

// A shader group (ShaderLayer, ConnectShaderLayers): its surface layers run
// in order on one grid, each from the Ci and Oi the one before it left;
// a connection binds an output parameter of an earlier layer to an input
// parameter of a later one before that layer runs.
struct ShaderConnection {
  int from = 0, to = 0;  // layer indices, from < to
  std::string output, input;
};
struct ShaderGroup {
  std::vector<std::string> names;  // the layers' handles
  std::vector<std::shared_ptr<const ShaderBinding>> layers;
  std::vector<ShaderConnection> connections;
  int Find(std::string_view name) const {
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return int(i);
    return -1;
  }
};

struct Light {
  ShaderBinding shader;
  std::string handle;
  // --- shade: AreaLightSource lights keep the geometry declared after them
  // (until its AttributeEnd); sampling it for illumination is issue 13.
  // The pointers are valid until the hider starts: it frees each primitive
  // after its last bucket, so whatever samples them must copy them first.
  bool area = false;
  std::vector<const Primitive*> geometry;
};

// A user attribute or option (Attribute "user" "float foo" [1]) as
// attribute()/option() return it: floats or strings.
struct QueryValue {
  std::vector<float> f;
  std::vector<std::string> s;
};

struct Attributes {
  float color[3] = {1, 1, 1};
  float opacity[3] = {1, 1, 1};
  std::shared_ptr<const ShaderBinding> surface;  // null: the default surface
  // Non-null only while surface is the last layer of this shader group
  // (Surface clears it, ShaderLayer sets both): hit shading and messages
  // see surface, ShadeGrid runs every layer.
  std::shared_ptr<const ShaderGroup> surfaceGroup;
  std::vector<int> lights;  // indices into the frame's lights, switched on
  float shadingRate = 1;
  bool smoothShading = false;  // ShadingInterpolation "smooth"
  int sides = 2;
  // Orientation: "outside" / "inside" are relative to the handedness of
  // the primitive's transformation (reverse: inside), "lh" / "rh" absolute
  // (reverse: rh); ReverseOrientation toggles either.
  bool absoluteOrientation = false;
  bool reverseOrientation = false;
  bool matte = false;
  float textureCoords[8] = {0, 0, 1, 0, 0, 1, 1, 1};  // s,t at the four (u,v) corners
  // --- geom: Basis (RISpec 4.2): the spline bases of bicubic patches and
  // cubic curves, row-major as RiBasis gives them (a segment is
  // [t^3 t^2 t 1] * basis * [4 control values]), and the control points
  // between one segment and the next.
  ri::Matrix uBasis{-1, 3, -3, 1, 3, -6, 3, 0, -3, 3, 0, 0, 1, 0, 0, 0};  // bezier
  ri::Matrix vBasis{-1, 3, -3, 1, 3, -6, 3, 0, -3, 3, 0, 0, 1, 0, 0, 0};
  int uStep = 3, vStep = 3;
  std::shared_ptr<const TrimLoops> trimLoops;  // TrimCurve (nupatch.h); null: none
  // --- end geom

  // --- shade: displacement, volume shaders, displacement bound, user attributes
  std::shared_ptr<const ShaderBinding> displacement, atmosphere, interior, exterior;
  // Attribute "displacementbound" "sphere" r "coordinatesystem" s: how far
  // displacement may move points, as a sphere of radius r in space s
  // ("object" = the primitive's own space, else cameraFromBoundSpace).
  float displacementBound = 0;
  std::string boundSpace = "object";
  bool boundInObject = true;
  Xform cameraFromBoundSpace;
  // Attribute values attribute() reads by "name:param" ("user:foo",
  // "identifier:name", ...), as the RIB gave them.
  std::map<std::string, QueryValue> userAttributes;
  int areaLight = -1;  // the AreaLightSource this geometry belongs to (index into the frame's lights)

  // --- features: Attribute "cull" "hidden" / "backfacing" (PRMan's names).
  // hidden 0: grids behind opaque samples are still diced and shaded (for
  // bake3d and other side effects of this object). backfacing 0: one-sided
  // grids wholly facing away are still shaded (they are never visible).
  bool cullHidden = true;
  bool cullBackfacing = true;

  // --- mblur2: GeometricApproximation "motionfactor" / "focusfactor" (0:
  // off): how much coarser primitives dice that blur over many pixels
  // (blurrate.h). 1 by default, as Aqsis: shading detail finer than the
  // blur is smeared away anyway (camera.rib: 0.0013 RMS from the finer
  // dicing at a third of the micropolygons).
  float motionFactor = 1, focusFactor = 1;
  // --- sweep: level of detail. Detail's bound, as its raster area (the box
  // of its projected corners, times RelativeDetail; < 0 without a Detail),
  // and DetailRange's minvisible, lowertransition, uppertransition,
  // maxvisible (RISpec 4.1.5).
  double detail = -1;
  float detailRange[4] = {0, 0, 1e38f, 1e38f};
  // `Attribute "trace" "float bias" [b]`: this object's ray bias (< 0: none
  // given, rays start half a micropolygon off the surface; MicropolygonBias).
  float traceBias = -1;
  // --- cracks: the leaf of the solid (csg.h) this geometry bounds, inside
  // SolidBegin "primitive"; null outside solids. Keeps its tree alive.
  std::shared_ptr<const struct CsgNode> solid;
  // Whether only the front side is drawn: Sides 1, except for a solid's
  // surfaces, which CSG needs from both sides.
  bool OneSided() const { return sides == 1 && !solid; }
};

}  // namespace shl::reyes
