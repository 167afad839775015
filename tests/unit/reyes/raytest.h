// Test helpers shared by the ray-tracing tests (trace_test.cpp,
// raykinds_test.cpp, ray_test.cpp, area_test.cpp, mblur_test.cpp,
// tracespace_test.cpp, gathertrace_test.cpp): shaders
// written beside the test RIB, a record of a render's warnings, a ground
// square seen straight on or under a tilted camera, and the form factor of
// a disk over it.
#pragma once

#include <cmath>
#include <fstream>
#include <mutex>
#include <string>
#include <vector>

#include "tests/unit/reyes/reyestest.h"
#include "util/error.h"

namespace shl::reyes::raytest {

inline void WriteShader(const std::string& name, const std::string& source) {
  std::ofstream(TestDir() + name + ".sl") << source;
}

// Keeps the warnings of a render.
struct Warnings : ErrorHandler {
  std::mutex mutex;
  std::vector<std::string> messages;
  void Report(const Diagnostic& d) override {
    std::lock_guard<std::mutex> lock(mutex);
    if (d.severity == Severity::Warning) messages.push_back(d.message);
  }
  int Count(const std::string& part) {
    int n = 0;
    for (const std::string& m : messages) n += m.find(part) != std::string::npos;
    return n;
  }
};

// An orthographic view up the +z axis of a 2 x 2 ground square at world
// z = 0 (camera z = 1), 9 x 9 pixels, one unjittered sample each: pixel
// (4 + k, 4) sees x = 2k/9, y = 0, and pixel (4, 4 - m) y = 2m/9. World
// and camera space differ by the translation only. `world` opens the world
// block (attributes for the ground and everything `above` it, which lies
// behind the ground as the camera sees it).
// The options of that view, float output (before its camera transform).
inline const std::string kGroundOptions =
    "Format 9 9 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\nPixelSamples 1 1\n"
    "PixelFilter \"box\" 1 1\nHider \"hidden\" \"jitter\" [0]\nShadingRate 0.25\n";

inline std::string GroundView(const std::string& world, const std::string& surface, const std::string& above) {
  return kGroundOptions + "ShadingInterpolation \"smooth\"\nTranslate 0 0 1\nWorldBegin\n" + world + "AttributeBegin\n" +
         surface + "\nPolygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]\nAttributeEnd\n" + above + "\nWorldEnd\n";
}

// Cosine-weighted form factor from a point to a parallel disk of radius r
// at height h whose axis passes at distance a from the point (the
// differential-area-to-disk form factor: the point's cosine-weighted
// occlusion by the disk, or its irradiance from a disk of radiance 1/pi).
inline double DiskFormFactor(double r, double h, double a) {
  if (a < 1e-9) return r * r / (r * r + h * h);
  const double H = h / a, R = r / a;
  return 0.5 * (1 - (1 + H * H - R * R) / std::sqrt(std::pow(1 + H * H + R * R, 2) - 4 * R * R));
}

// A 2 x 2 ground square at world z = 0 whose surface is `ground`, under a
// disk of radius 1 at height 0.8 (`diskLook`: its attribute lines), seen by
// an orthographic camera tilted by 60 degrees and turned by 25 about the
// world's z (so camera and world axes differ), 33 x 33 pixels, one
// unjittered sample each; both are visible to diffuse rays.
inline std::string TiltedGroundUnderDisk(const std::string& ground, const std::string& diskLook = "") {
  return "Format 33 33 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\nPixelSamples 1 1\n"
         "PixelFilter \"box\" 1 1\nHider \"hidden\" \"jitter\" [0]\nShadingRate 1\n"
         "Translate 0 0 3\nRotate -60 1 0 0\nRotate 25 0 0 1\nWorldBegin\n"
         "Attribute \"visibility\" \"int diffuse\" [1]\n"
         "AttributeBegin\nSurface \"" + ground + "\"\nPolygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]\nAttributeEnd\n"
         "AttributeBegin\n" + diskLook + "Translate 0 0 0.8\nDisk 0 1 360\nAttributeEnd\nWorldEnd\n";
}

}  // namespace shl::reyes::raytest
