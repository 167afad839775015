// The camera options of the tools that take a look-at camera (meshtoptc's
// bake camera, shref's view), spelled as in ptcview and bkmview:
//   --look-from x,y,z  --look-at x,y,z  --up x,y,z  --fov degrees (shorter
//   side)  --resolution WxH
// with --lookfrom/--lookat as aliases. Header-only: the tools that use it
// link the pipeline library for BakeCamera.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "tools/common/toolmain.h"
#include "pipeline/camera.h"

namespace shl {

struct CameraOptions {
  std::string from, at, up = "0,1,0", resolution = "640x480";
  float fov = float(kDefaultFovDegrees);

  // what: "bake camera" or "camera", for the help text.
  void AddTo(CLI::App& app, const std::string& what) {
    auto* fromOpt = app.add_option("--look-from,--lookfrom", from, what + " position x,y,z");
    auto* atOpt = app.add_option("--look-at,--lookat", at, what + " target x,y,z");
    fromOpt->needs(atOpt);
    atOpt->needs(fromOpt);
    app.add_option("--up", up, what + " up vector")->capture_default_str();
    app.add_option("--fov", fov, what + " field of view in degrees (shorter image side)")->capture_default_str();
    app.add_option("--resolution", resolution, what + " image size WxH")->capture_default_str();
  }
  bool Given() const { return !from.empty(); }
  // The checked camera; a bad value is a UsageError naming its option.
  BakeCamera Parse() const {
    BakeCamera cam;
    cam.from = RequireOption(ParseVec3(from, "--look-from"));
    cam.at = RequireOption(ParseVec3(at, "--look-at"));
    cam.up = RequireOption(ParseVec3(up, "--up"));
    cam.fovDegrees = fov;
    const auto res = RequireOption(ParseResolution(resolution, "--resolution"));
    cam.width = res[0], cam.height = res[1];
    RequireOption(cam.Validate());
    return cam;
  }
};

}  // namespace shl
