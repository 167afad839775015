// Shader groups, as PRMan 16 writes them:
//   ShaderGroupBegin
//   ShaderLayer "surface" "texmap" "layer1" "string texturename" ["grid.tex"]
//   ShaderLayer "surface" "matte" "layer2"
//   ConnectShaderLayers "surface" "layer1" "Cout" "layer2" "Cs"
//   ShaderGroupEnd
// ShaderGroupBegin/End are optional (Aqsis' example writes none): layers
// that follow one another without a Surface between them form one group.
// The group's last layer becomes the attribute state's surface, so hit
// shading and message passing see it; ShadeGrid (shading.cpp) runs them all.
#include <string>

#include "renderer/reyes/renderer.h"
#include "renderer/sl/ast.h"
#include "renderer/sl/program.h"

namespace shl::reyes {

namespace {

// The parameter register of a program by name, or null.
const sl::Reg* ParamReg(const sl::Program& p, std::string_view name) {
  const int r = p.FindReg(std::string(name), sl::RegKind::Param);
  return r < 0 ? nullptr : &p.regs[size_t(r)];
}

// The surface globals a connection may read or set (Aqsis' example feeds a
// texture layer's output into matte's Cs), with their float counts.
int GlobalComponents(std::string_view name) {
  for (const char* g : {"Cs", "Os", "Ci", "Oi", "P", "N", "Ng", "I", "dPdu", "dPdv"})
    if (name == g) return 3;
  for (const char* g : {"s", "t", "u", "v", "du", "dv"})
    if (name == g) return 1;
  return 0;
}

// The float count of a connectable end (a non-array, non-string parameter,
// an output one if `output`, or a global), or 0 with *why set.
int EndComponents(const sl::Program& p, std::string_view name, bool output, std::string* why) {
  if (const sl::Reg* r = ParamReg(p, name)) {
    if (output && !r->output) *why = "\"" + std::string(name) + "\" of \"" + p.name + "\" is not an output parameter";
    else if (r->arrayLen >= 0 || r->type == sl::BaseType::String)
      *why = "\"" + std::string(name) + "\" of \"" + p.name + "\" is an array or a string (not connected)";
    else return sl::Components(r->type);
    return 0;
  }
  if (const int c = GlobalComponents(name)) return c;
  *why = "\"" + p.name + "\" has no parameter \"" + std::string(name) + "\"";
  return 0;
}

}  // namespace

void Renderer::ShaderGroupBegin() { startShaderGroup_ = true; }
void Renderer::ShaderGroupEnd() { startShaderGroup_ = true; }

void Renderer::ShaderLayer(std::string_view type, std::string_view name, std::string_view layerName,
                           const ri::ParamList& params) {
  const std::string what = "ShaderLayer \"" + std::string(type) + "\" \"" + std::string(name) + "\"";
  if (type != "surface") return Warn(what + ": only surface layers are run, ignored");
  auto binding = std::make_shared<ShaderBinding>();
  if (!BindShader(name, "ShaderLayer", params, *binding)) return;  // BindShader said why
  if (binding->program->shaderType != "surface")
    return Warn(what + ": is a " + binding->program->shaderType + " shader, not a surface, ignored");
  Attributes& at = MutableAttributes();
  const bool continues = !startShaderGroup_ && at.surfaceGroup;
  startShaderGroup_ = false;
  auto group = continues ? std::make_shared<ShaderGroup>(*at.surfaceGroup) : std::make_shared<ShaderGroup>();
  if (group->Find(layerName) >= 0) return Warn(what + ": a layer \"" + std::string(layerName) + "\" exists, ignored");
  group->names.emplace_back(layerName);
  group->layers.push_back(binding);
  at.surface = std::move(binding);
  at.surfaceGroup = std::move(group);
}

void Renderer::ConnectShaderLayers(std::string_view type, std::string_view layer1, std::string_view variable1,
                                   std::string_view layer2, std::string_view variable2) {
  const std::string what = "ConnectShaderLayers \"" + std::string(layer1) + "\" \"" + std::string(variable1) +
                           "\" -> \"" + std::string(layer2) + "\" \"" + std::string(variable2) + "\"";
  if (type != "surface") return Warn(what + ": only surface layers are run, ignored");
  Attributes& at = MutableAttributes();
  if (!at.surfaceGroup) return Warn(what + ": no shader group is open, ignored");
  const ShaderGroup& g = *at.surfaceGroup;
  const int from = g.Find(layer1), to = g.Find(layer2);
  if (from < 0 || to < 0) return Warn(what + ": no layer \"" + std::string(from < 0 ? layer1 : layer2) + "\", ignored");
  if (from >= to) return Warn(what + ": a layer can only feed the layers after it, ignored");
  const sl::Program& a = *g.layers[size_t(from)]->program;
  const sl::Program& b = *g.layers[size_t(to)]->program;
  std::string why;
  const int outComps = EndComponents(a, variable1, true, &why);
  const int inComps = outComps ? EndComponents(b, variable2, false, &why) : 0;
  if (!outComps || !inComps) return Warn(what + ": " + why + ", ignored");
  if (outComps != inComps) return Warn(what + ": the two differ in type, ignored");
  auto next = std::make_shared<ShaderGroup>(g);
  next->connections.push_back({from, to, std::string(variable1), std::string(variable2)});
  at.surfaceGroup = std::move(next);
}

}  // namespace shl::reyes
