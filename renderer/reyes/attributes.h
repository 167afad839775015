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

  // --- subdiv: the v basis and step of Basis, which Curves "cubic" use
  // (RISpec's default: bezier, step 3).
  ri::Matrix vBasis = {-1, 3, -3, 1, 3, -6, 3, 0, -3, 3, 0, 0, 1, 0, 0, 0};
  int vStep = 3;
};

}  // namespace shl::reyes
