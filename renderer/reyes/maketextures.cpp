// MakeTexture, MakeLatLongEnvironment, MakeCubeFaceEnvironment and
// MakeShadow: the texture files are written when the request arrives (as in
// PRMan), through util/maketexture.h. Paths are relative to the working
// directory, like Display's. A file that cannot be made is an error of the
// request (file:line:col); the RIB goes on.
#include "renderer/reyes/renderer.h"
#include "util/maketexture.h"

namespace shl::reyes {

namespace {

TextureMakeOptions MakeOptions(std::string_view sWrap, std::string_view tWrap, std::string_view filter, float sWidth,
                           float tWidth) {
  TextureMakeOptions o;
  o.swrap = std::string(sWrap);
  o.twrap = std::string(tWrap);
  o.filter = std::string(filter);
  o.swidth = sWidth;
  o.twidth = tWidth;
  return o;
}

}  // namespace

bool Renderer::SandboxRefuses(const char* request) {
  if (!config_.sandboxed) return false;
  Warn(std::string(request) + ": a sandboxed renderer writes no files, skipped");
  return true;
}

void Renderer::ReportMade(const char* request, const Status& made, const ri::ParamList& params) {
  // RISpec defines no parameters for these requests; renderers' own ones
  // (PRMan's "compression", "resize") do not change a lookup here.
  for (const ri::Param& p : params) Warn(std::string(request) + ": parameter \"" + p.name + "\" ignored");
  if (!made) Fail(std::string(request) + ": " + made.message());
}

void Renderer::MakeTexture(std::string_view picture, std::string_view texture, std::string_view sWrap,
                           std::string_view tWrap, std::string_view filter, float sWidth, float tWidth,
                           const ri::ParamList& params) {
  if (SandboxRefuses("MakeTexture")) return;
  ReportMade("MakeTexture",
             MakeTextureFile(std::string(picture), std::string(texture), MakeOptions(sWrap, tWrap, filter, sWidth, tWidth)),
             params);
}

void Renderer::MakeLatLongEnvironment(std::string_view picture, std::string_view texture, std::string_view filter,
                                      float sWidth, float tWidth, const ri::ParamList& params) {
  if (SandboxRefuses("MakeLatLongEnvironment")) return;
  ReportMade("MakeLatLongEnvironment",
             MakeLatLongEnvironmentFile(std::string(picture), std::string(texture),
                                        MakeOptions("periodic", "clamp", filter, sWidth, tWidth)),
             params);
}

void Renderer::MakeCubeFaceEnvironment(std::string_view px, std::string_view nx, std::string_view py,
                                       std::string_view ny, std::string_view pz, std::string_view nz,
                                       std::string_view texture, float fov, std::string_view filter, float sWidth,
                                       float tWidth, const ri::ParamList& params) {
  if (SandboxRefuses("MakeCubeFaceEnvironment")) return;
  const std::array<std::string, 6> faces = {std::string(px), std::string(nx), std::string(py),
                                            std::string(ny), std::string(pz), std::string(nz)};
  ReportMade("MakeCubeFaceEnvironment",
             MakeCubeFaceEnvironmentFile(faces, std::string(texture), fov, MakeOptions("clamp", "clamp", filter, sWidth, tWidth)),
             params);
}

void Renderer::MakeShadow(std::string_view picture, std::string_view texture, const ri::ParamList& params) {
  if (SandboxRefuses("MakeShadow")) return;
  ReportMade("MakeShadow", MakeShadowFile(std::string(picture), std::string(texture)), params);
}

}  // namespace shl::reyes
