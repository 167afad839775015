// shrelight IN.ptc OUT.ptc --light ...: relights baked SH coefficients
// (thesis shRelight.sl; see pipeline/relight.h for the lights).
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "tools/common/toolmain.h"
#include "util/filecheck.h"
#include "pipeline/camera.h"
#include "pipeline/dominantlight.h"
#include "raytrace/mesh.h"
#include "raytrace/scene.h"
#include "pipeline/cloudio.h"
#include "pipeline/relight.h"

using namespace shl;

int main(int argc, char** argv) {
  Tool tool("shrelight", "Relight a baked SH point cloud with distant lights and environment maps");
  std::string input, output, frame = "eye", up = "z", layoutName = "thesis", windowName = "none",
      transferName = "diffuse";
  std::vector<std::string> lightArgs, occluders;
  bool keep = false, traceSun = false;
  double sunCone = kDefaultSunConeDegrees;
  int bands = 0;
  auto& app = tool.app();
  app.add_option("input", input, "point cloud baked by shbake (coeff_00..)")->required();
  app.add_option("output", output, "output point cloud (.ptc)")->required();
  app.add_option("--light,-l", lightArgs, "dir:x,y,z[:intensity] | env:map.exr[:degrees] | sh:coeffs.json[:degrees] (several are summed)")
      ->required();
  app.add_option("--frame", frame, "frame of the baked coefficients: eye (world2eye, shRelight.sl) | world")
      ->capture_default_str();
  app.add_option("--map-up", up, "up axis of the world for environment maps: z (thesis) | y")->capture_default_str();
  app.add_option("--layout", layoutName, "lat-long layout of env: maps, as shenv: thesis (phi = 2pi u) | blender")
      ->capture_default_str();
  app.add_option("--bands", bands, "use only the first bands of the bake (default: all)")->check(NonNegative());
  app.add_option("--window", windowName, "SH window of the environment against ringing: none | hanning | lanczos")
      ->capture_default_str();
  app.add_flag("--trace-sun", traceSun,
               "hybrid: take each env: map's sun (its brightest cone) out of the SH and ray trace it against "
               "--occluders, adding it to irradiance");
  app.add_option("--sun-cone", sunCone, "half-angle in degrees of the sun region --trace-sun takes out")
      ->capture_default_str()
      ->check(InRange(1e-3, 45.0));
  app.add_option("--occluders", occluders, "OBJ or PLY meshes that shadow the traced sun (several allowed)");
  app.add_option("--transfer", transferName,
                 "what the cloud was baked with, for the traced sun: diffuse (times n.l) | visibility")
      ->capture_default_str();
  app.add_flag("--keep", keep, "keep the input's channels (default: write only the relit ones)");
  return tool.Run(argc, argv, [&] {
    std::vector<LightSpec> lights;
    for (const std::string& a : lightArgs) lights.push_back(RequireOption(ParseLight(a)));
    const ShWindow window = RequireOption(ParseShWindow(windowName));
    const Transfer transfer = RequireOption(ParseTransfer(transferName));
    if (traceSun != !occluders.empty()) throw UsageError("--trace-sun and --occluders go together");
    if (traceSun) {
      bool anyMap = false;
      for (LightSpec& l : lights)
        if (l.kind == LightSpec::Kind::Environment) l.traceSun = true, l.sunConeDegrees = sunCone, anyMap = true;
      if (!anyMap) throw UsageError("--trace-sun needs an env: light");
    }
    const BakeFrame f = RequireOption(ParseBakeFrame(frame));
    if (up != "z" && up != "y") throw UsageError("--map-up: '" + up + "' is not one of z, y");
    const LatLongLayout layout = RequireOption(ParseLatLongLayout(layoutName));
    Require(CheckNotSameFile(input, output));
    const auto t0 = std::chrono::steady_clock::now();
    PtcCloud cloud = Require(LoadPtc(input));
    const auto t1 = std::chrono::steady_clock::now();
    // Consecutive float channels coeff_00, coeff_01, ...
    std::vector<int> coeffVars;
    for (;;) {
      const int v = cloud.ChannelIndex(CoefficientChannelName(int(coeffVars.size())));
      if (v < 0 || coeffVars.size() >= 100) break;
      if (cloud.header.variables[v].type != PtcType::Float)
        throw ToolError(input + ": channel " + CoefficientChannelName(int(coeffVars.size())) + " is not a float");
      coeffVars.push_back(v);
    }
    if (coeffVars.empty()) throw ToolError(input + ": no coeff_00 channel (bake it with shbake first)");
    int baked = 1;
    while (baked * baked < int(coeffVars.size())) ++baked;
    if (baked * baked != int(coeffVars.size()))
      throw ToolError(input + ": " + std::to_string(coeffVars.size()) +
                      " coefficient channels is not a square number of bands");
    if (bands == 0) bands = baked;
    if (bands < 1 || bands > baked)
      throw UsageError("--bands " + std::to_string(bands) + ": the cloud has " + std::to_string(baked) + " bands");
    const int nc = bands * bands;
    const Mat3 toFrame = f == BakeFrame::Eye ? Mat3(FromPtcMatrix(cloud.header.world2eye)) : Mat3(1.0f);
    if (std::abs(glm::determinant(toFrame)) < 1e-12f) throw ToolError(input + ": world2eye is singular");
    RelightBasis basis = Require(MakeRelightBasis(lights, bands, toFrame, up == "y" ? MapUp::Y : MapUp::Z, layout, window));

    const size_t n = cloud.size();
    std::vector<float> coeffs(n * size_t(nc));
    for (int i = 0; i < nc; ++i) {
      const std::vector<float>& ch = cloud.channels[coeffVars[i]];
      for (size_t p = 0; p < n; ++p) coeffs[p * nc + i] = ch[p];
    }
    for (size_t k = 0; k < coeffs.size(); ++k)
      if (!std::isfinite(coeffs[k]))
        throw ToolError(input + ": point " + std::to_string(k / nc) + ": coefficient " +
                        CoefficientChannelName(int(k % nc)) + " is not finite");
    std::vector<float> unoccluded(basis.hasDirectional ? n : 0);
    std::vector<Vec3> irradiance(basis.hasEnvironment ? n : 0);
    const auto t2 = std::chrono::steady_clock::now();
    if (Status s = Relight(basis, coeffs.data(), n, unoccluded.data(), irradiance.data()); !s)
      throw ToolError(input + ": " + s.message());
    if (!basis.traced.empty()) {
      Scene scene;
      for (const std::string& f : occluders) Require(scene.AddMesh(Require(LoadMesh(f)), f).status());
      Require(scene.Commit());
      Require(TraceLights(basis, scene, cloud.positions, cloud.normals, cloud.radii, transfer == Transfer::Diffuse,
                          irradiance.data()));
    }
    const auto t3 = std::chrono::steady_clock::now();

    std::vector<OutputChannel> outs;
    if (basis.hasDirectional) outs.push_back({PtcType::Float, "unoccluded"});
    if (basis.hasEnvironment) outs.push_back({PtcType::Color, "irradiance"});
    const int rf = (basis.hasDirectional ? 1 : 0) + (basis.hasEnvironment ? 3 : 0);
    std::vector<float> results(n * size_t(rf));
    for (size_t p = 0; p < n; ++p) {
      float* r = &results[p * rf];
      if (basis.hasDirectional) *r++ = unoccluded[p];
      if (basis.hasEnvironment) r[0] = irradiance[p].x, r[1] = irradiance[p].y, r[2] = irradiance[p].z;
    }
    std::vector<int> kept;
    PtcHeader header = Require(MakeOutputHeader(cloud.header, outs, keep, kept));
    Require(WriteCloud(output, cloud, header, kept, 0, n, results, rf));
    const auto t4 = std::chrono::steady_clock::now();
    auto s = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    tool.Summary("shrelight: %zu points, %d bands, %zu light(s): read %.3f s, relight %.4f s, write %.3f s\n", n,
                 bands, lights.size(), s(t0, t1), s(t2, t3), s(t3, t4));
    for (const RelightBasis::TracedLight& l : basis.traced)
      tool.Summary("shrelight: traced sun towards (%.4f, %.4f, %.4f), irradiance (%.4g, %.4g, %.4g)\n",
                   l.direction.x, l.direction.y, l.direction.z, l.intensity.x, l.intensity.y, l.intensity.z);
    return 0;
  });
}
