#include "tools/shpass/jobs.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "ptc/ptccamera.h"
#include "renderer/ri/writer.h"
#include "tools/shpass/envlight.h"

namespace shl::shpass {
namespace {

namespace fs = std::filesystem;

std::string Quoted(const std::string& s) { return ri::QuotedRibString(s); }

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string Triple(const Vec3& v) { return "[" + Num(v.x) + " " + Num(v.y) + " " + Num(v.z) + "]"; }

// A column-vector matrix as RIB's 16 numbers (row vectors: the transpose,
// which is glm's column-major storage read in order).
std::string RibMatrix(const DMat4& m) {
  std::string s = "[";
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) s += (c + r ? " " : "") + Num(std::abs(m[c][r]) < 1e-12 ? 0 : m[c][r]);
  return s + "]";
}

DVec3 D(const Vec3& v) { return DVec3(v.x, v.y, v.z); }

// An up vector not parallel to the view from a to b.
DVec3 UpFor(const Vec3& from, const Vec3& to) {
  const DVec3 view = glm::normalize(D(to - from));
  return std::abs(view.y) > 0.99 ? DVec3(1, 0, 0) : DVec3(0, 1, 0);
}

// The light's own space: origin at from, +z towards to (the frame shLight's
// "shader" space is in), as a light-to-world matrix.
DMat4 LightToWorld(const Light& l) {
  return glm::inverse(PtcCamera::LookAt(D(l.from), D(l.to), UpFor(l.from, l.to), 90, 1, 1).worldToEye);
}

// What every job's RIB starts with, up to WorldBegin: the scene camera, or
// the light's when a depth map is made from it.
struct View {
  int width, height;
  double fov;
  DMat4 worldToCamera;
};

View SceneView(const PassFile& f) {
  return {f.width, f.height, f.fov,
          PtcCamera::LookAt(D(f.lookFrom), D(f.lookAt), D(f.up), f.fov, f.width, f.height).worldToEye};
}

View LightView(const Light& l, int size) {
  // The cone fits the map with a little room (the depth map covers the lit area).
  const double fov = std::min(170.0, 2.0 * l.coneAngle + 2.0);
  return {size, size, fov, PtcCamera::LookAt(D(l.from), D(l.to), UpFor(l.from, l.to), fov, size, size).worldToEye};
}

std::string Header(const PassFile& f, const Job& job, const View& v, float shadingRate) {
  std::ostringstream o;
  // No pass file name here: the RIB is the job's recipe, and renaming or
  // copying the pass file must not remake anything.
  o << "##RenderMan RIB\n# shpass: scene " << f.scene << ", " << job.Label() << "\n";
  o << "FrameBegin " << job.frame << "\n";
  o << "Format " << v.width << " " << v.height << " 1\n";
  o << "Projection \"perspective\" \"fov\" [" << Num(v.fov) << "]\n";
  o << "Transform " << RibMatrix(v.worldToCamera) << "\n";
  o << "ShadingRate " << Num(shadingRate) << "\n";
  return o.str();
}

std::string Geometry(const PassFile& f, int frame) {
  std::string s;
  for (size_t i = 0; i < f.geometry.size(); ++i) s += "ReadArchive " + Quoted(f.Geometry(i, frame)) + "\n";
  return s;
}

const char* kEnd = "WorldEnd\nFrameEnd\n";

// A bake pass: every grid in view is shaded (no hidden-surface culling), no image.
const char* kBakeHider = "Hider \"null\"\nDisplay \"null\" \"null\" \"rgba\"\n";

// The scene's geometry made visible to rays in passes that trace (gather,
// occlusion, area-light shadows): shrender, like PRMan, makes objects
// visible to the camera only unless told (docs/render.md).
const char* kRayVisible = "Attribute \"visibility\" \"int diffuse\" [1] \"int specular\" [1] \"int transmission\" [1]\n";
// The passes that cast shadow rays (the final pass' traced sun, the area
// lights) leave a hit's opacity to its surface shader: a scene's cut-out
// surface keeps its transparent shadow. The renderer runs that shader
// without lights when its Oi cannot depend on them (matte's Oi = Os), so a
// hit no longer runs a light loop whose own shadow rays hit and shade again
// (n area-light samples or sun lights cost about n^2 rays a point before).

// A float image keeps the values as rendered (no quantizing, no clipping at 1).
std::string BeautyDisplay(const std::string& image, const Pass& p) {
  return "Display " + Quoted(image) + (p.floatImage ? " \"openexr\" \"rgba\"\nQuantize \"rgba\" 0 0 0 0\n" : " \"file\" \"rgba\"\n") +
         "Hider \"hidden\"\nPixelSamples 4 4\n";
}

// shLight's window for a cone of the light's half-angle (shLight lights the
// cone of atan(sqrt 2 max(width + wedge, height + hedge))).
float ShLightWidth(const Light& l) { return float(std::tan(l.coneAngle * M_PI / 180) / std::sqrt(2.0)); }

std::string Radians(float degrees) { return Num(degrees * M_PI / 180); }

// --- shpass4: the final pass' texture3d filter radius unless the pass file
// gives one: half a micropolygon's side at the camera's look-at distance (a
// pixel's footprint there times the square root of the pass' shading rate),
// as PRMan sizes texture3d's filter by the micropolygon. That is below the
// bake's point spacing (RenderSH's shading rate is coarser), so lookups read
// the finest level the points filled, trilinearly. A fixed 0.5 world units
// blurred the 10-unit bunny's shadowed irradiance over voxels of one unit:
// examples/bunny/quality measured 20.4% against the reference where the
// point-cloud path has 15.7%, 16.3% with this radius.
float FilterRadius(const PassFile& f, const Pass& p) {
  if (p.filterRadius >= 0) return p.filterRadius;
  const double distance = glm::length(D(f.lookAt - f.lookFrom));
  const double pixel = 2 * distance * std::tan(f.fov * M_PI / 360) / std::min(f.width, f.height);
  return float(0.5 * pixel * std::sqrt(double(p.shadingRate)));
}

std::string Percent(double share) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", 100 * share);
  return buf;
}

// --- shpass3: the final pass' lights of an SH light source: shEnvLight over
// its brick map, and with trace_sun (or "auto" and a dominant sun) one
// shSunLight per distinct direction of the sun's samples (world directions;
// the lights are declared in world space), each with its samples' share of
// the sun's irradiance and a shadow ray.
std::string EnvironmentLights(const Light& l, const EnvironmentLighting& lighting, const std::string& map, const Pass& p,
                              float filterRadius, int& handle) {
  std::string s = "LightSource \"shEnvLight\" " + std::to_string(handle++) + " \"float intensity\" [" + Num(l.intensity) +
                  "] \"color lightcolor\" " + Triple(l.color) + " \"string shPointCloud\" [" + Quoted(map) +
                  "] \"float shFilterRadius\" [" + Num(filterRadius) + "]\n";
  // Why the sun is (not) traced, for whoever reads the RIB.
  if (lighting.sunShare >= 0)
    s += "# " + l.name + ": the map's brightest " + Num(l.sunCone) + "-degree cone holds " + Percent(lighting.sunShare) +
         " of its light: " +
         (lighting.sun.empty() ? "no dominant sun, the whole map through SH\n"
                               : "ray traced as " + std::to_string(lighting.sun.size()) + " shSunLight (one a direction of its samples), the rest through SH\n");
  for (const EnvironmentLighting::SunSample& sun : lighting.sun)
    s += "LightSource \"shSunLight\" " + std::to_string(handle++) + " \"float intensity\" [" + Num(l.intensity) +
         "] \"color lightcolor\" " + Triple(l.color * sun.irradiance) + " \"vector direction\" " + Triple(sun.towards) +
         " \"float bias\" [" + Num(p.bias) + "]\n";
  return s;
}

class Builder {
 public:
  Builder(const PassFile& f, int first, int last) : f_(f), first_(first), last_(last) {}

  std::vector<Job> Build() {
    for (const Pass& p : f_.passes)
      for (int frame = first_; frame <= last_; ++frame) Add(p, frame);
    return std::move(jobs_);
  }

 private:
  Job& NewJob(const Pass& p, const std::string& light, int frame, const std::string& step, const std::string& ext) {
    Job j;
    j.pass = p.name;
    j.light = light;
    j.frame = frame;
    j.step = step;
    const std::string stem = step.empty() ? p.name : p.name + "-" + step;
    j.recipePath = f_.Output(stem, light, frame, ext);
    for (size_t i = 0; i < f_.geometry.size(); ++i) j.inputs.push_back(f_.Geometry(i, frame));
    jobs_.push_back(std::move(j));
    return jobs_.back();
  }

  // The output of pass `name` (per light) for a frame.
  std::string Out(const std::string& pass, const std::string& light, int frame, const std::string& ext) const {
    return f_.Output(pass, light, frame, ext);
  }

  void Add(const Pass& p, int frame) {
    const PassFile& f = f_;
    const std::string input = p.inputs.empty() ? "" : p.inputs[0];
    switch (p.kind) {
      case PassKind::RenderSH: {
        Job& j = NewJob(p, "", frame, "", ".rib");
        const std::string cloud = Out(p.name, "", frame, ".ptc");
        j.outputs = {cloud};
        j.recipe = [&f, p, j, cloud](const OutputNames& names) {
          return Header(f, j, SceneView(f), p.shadingRate) + kBakeHider + "WorldBegin\n" + kRayVisible +
                 "Surface \"shBake\" \"string Filename\" [" + Quoted(names(cloud)) + "] \"float Samples\" [" +
                 Num(p.samples) + "] \"float Bias\" [" + Num(p.bias) + "]" + (p.diffuseTransfer ? " \"float Diffuse\" [1]" : "") +
                 "\n" + Geometry(f, j.frame) + kEnd;
        };
        break;
      }
      case PassKind::BakeSHLighting:
        for (const Light& l : f.lights) {
          Job& j = NewJob(p, l.name, frame, "", ".rib");
          const std::string sh = Out(input, "", frame, ".ptc"), cloud = Out(p.name, l.name, frame, ".ptc");
          const float rate = f.Find(input)->shadingRate;  // the same points as the SH bake
          j.inputs.push_back(sh);
          j.outputs = {cloud};
          if (l.Environment()) {
            j.inputs.push_back(l.map);
            j.recipe = [&f, j, sh, cloud, rate, lighting = Lighting(l)](const OutputNames& names) {
              std::string coefficients;
              for (const Vec3& c : lighting.coefficients) coefficients += (coefficients.empty() ? "" : "  ") + Num(c.x) + " " + Num(c.y) + " " + Num(c.z);
              return Header(f, j, SceneView(f), rate) + kBakeHider + "WorldBegin\n" +
                     "Surface \"shRelightEnv\" \"string InPointCloud\" [" + Quoted(sh) + "] \"string OutPointCloud\" [" +
                     Quoted(names(cloud)) + "]\n    \"uniform color[16] LightSH\" [" + coefficients + "]\n" +
                     Geometry(f, j.frame) + kEnd;
            };
            continue;
          }
          j.recipe = [&f, l, j, sh, cloud, rate](const OutputNames& names) {
            const std::string light =
                l.distant ? "LightSource \"distantlight\" 1 \"point from\" " + Triple(l.from) + " \"point to\" " + Triple(l.to)
                          : "LightSource \"pointlight\" 1 \"point from\" " + Triple(l.from);
            return Header(f, j, SceneView(f), rate) + kBakeHider + "WorldBegin\n" + light + "\n" +
                   "Surface \"shRelight\" \"string InPointCloud\" [" + Quoted(sh) + "] \"string OutPointCloud\" [" +
                   Quoted(names(cloud)) + "]\n" + Geometry(f, j.frame) + kEnd;
          };
        }
        break;
      case PassKind::MakeSH:
        for (const Light& l : f.lights) {
          Job& j = NewJob(p, l.name, frame, "", ".cmd");
          j.runner = Job::Runner::BrickMake;
          j.inputs = {Out(input, l.name, frame, ".ptc")};
          const std::string cloud = j.inputs[0], map = Out(p.name, l.name, frame, ".bkm");
          j.outputs = {map};
          const float maxError = p.maxError;
          j.recipe = [cloud, map, maxError](const OutputNames& names) {
            return "--maxerror\n" + Num(maxError) + "\n" + cloud + "\n" + names(map) + "\n";
          };
        }
        break;
      case PassKind::Final: {
        Job& j = NewJob(p, "", frame, "", ".rib");
        const std::string image = Out(p.name, "", frame, p.ImageExtension());
        for (const Light& l : f.lights) j.inputs.push_back(Out(input, l.name, frame, ".bkm"));
        j.outputs = {image};
        bool traced = false;
        std::vector<EnvironmentLighting> lighting;  // per light (empty for spot and distant lights)
        for (const Light& l : f.lights) {
          lighting.push_back(l.Environment() ? Lighting(l) : EnvironmentLighting{});
          traced = traced || !lighting.back().sun.empty();
        }
        j.recipe = [&f, p, j, image, input, lighting, traced, surface = Surface(p)](const OutputNames& names) {
          std::string lights;
          int handle = 1;
          for (size_t i = 0; i < f.lights.size(); ++i) {
            const Light& l = f.lights[i];
            if (l.Environment()) {
              lights += EnvironmentLights(l, lighting[i], f.Output(input, l.name, j.frame, ".bkm"), p, FilterRadius(f, p), handle);
              continue;
            }
            const std::string w = Num(ShLightWidth(l));
            lights += "TransformBegin\nConcatTransform " + RibMatrix(LightToWorld(l)) + "\nLightSource \"shLight\" " +
                      std::to_string(handle++) + " \"float intensity\" [" + Num(l.intensity) +
                      "] \"color lightcolor\" " + Triple(l.color) + " \"float width\" [" + w + "] \"float height\" [" +
                      w + "] \"float wedge\" [0] \"float hedge\" [0] \"string shPointCloud\" [" +
                      Quoted(f.Output(input, l.name, j.frame, ".bkm")) + "] \"float shFilterRadius\" [" +
                      Num(FilterRadius(f, p)) + "]\nTransformEnd\n";
          }
          return Header(f, j, SceneView(f), p.shadingRate) + BeautyDisplay(names(image), p) + "WorldBegin\n" +
                 (traced ? kRayVisible : "") + lights + surface + Geometry(f, j.frame) + kEnd;
        };
        break;
      }
      case PassKind::AO:
      case PassKind::PointAO: {
        const bool pointBased = p.kind == PassKind::PointAO;
        std::string area;
        if (pointBased) {
          // The disks point-based occlusion rasterises: every shading point's
          // area, baked from the same camera at the area bake's shading rate
          // (areashadingrate, RenderSH's 10 unless given).
          Job& a = NewJob(p, "", frame, "area", ".rib");
          area = Out(p.name + "-area", "", frame, ".ptc");
          a.outputs = {area};
          a.recipe = [&f, a, area, rate = p.areaShadingRate](const OutputNames& names) {
            return Header(f, a, SceneView(f), rate) + kBakeHider + "WorldBegin\nSurface \"bake_area\" \"string filename\" [" +
                   Quoted(names(area)) + "]\n" + Geometry(f, a.frame) + kEnd;
          };
        }
        Job& j = NewJob(p, "", frame, "", ".rib");
        const std::string image = Out(p.name, "", frame, p.ImageExtension());
        if (pointBased) j.inputs.push_back(area);
        j.outputs = {image};
        j.recipe = [&f, p, j, image, area, pointBased, surface = Surface(p)](const OutputNames& names) {
          std::string lights;
          int handle = 1;
          for (const Light& l : f.lights) {
            if (l.Environment()) continue;  // the baselines draw lights at a position
            lights += "TransformBegin\nConcatTransform " + RibMatrix(LightToWorld(l)) + "\nLightSource \"aospot\" " +
                      std::to_string(handle++) + " \"float intensity\" [" + Num(l.intensity) +
                      "] \"color lightcolor\" " + Triple(l.color) + " \"float coneangle\" [" + Radians(l.coneAngle) +
                      "] \"float samples\" [" + Num(p.samples) + "] \"float maxdist\" [" + Num(p.maxDist) +
                      "] \"float bias\" [" + Num(p.bias) + "]";
            if (pointBased) lights += " \"float pointbased\" [1] \"string filename\" [" + Quoted(area) + "]";
            lights += "\nTransformEnd\n";
          }
          return Header(f, j, SceneView(f), p.shadingRate) + BeautyDisplay(names(image), p) + "WorldBegin\n" +
                 (pointBased ? "" : kRayVisible) + lights + surface + Geometry(f, j.frame) + kEnd;
        };
        break;
      }
      case PassKind::ShadowMap: {
        std::vector<std::string> maps;
        for (const Light& l : f.lights) {
          if (l.Environment()) continue;  // the baselines draw lights at a position
          // The depth pass from the light, then MakeShadow of its picture,
          // in one RIB (as a RenderMan shadow pass does).
          Job& d = NewJob(p, l.name, frame, "depth", ".rib");
          const std::string depth = Out(p.name + "-depth", l.name, frame, ".z.tif");
          const std::string map = Out(p.name, l.name, frame, ".shd");
          d.outputs = {depth, map};
          d.recipe = [&f, l, d, depth, map, p](const OutputNames& names) {
            return Header(f, d, LightView(l, p.mapSize), 1) + "PixelSamples 1 1\nPixelFilter \"box\" 1 1\n" +
                   "Hider \"hidden\" \"jitter\" [0] \"depthfilter\" \"midpoint\"\n" + "Display " +
                   Quoted(names(depth)) + " \"zfile\" \"z\"\nWorldBegin\n" + Geometry(f, d.frame) + kEnd +
                   "MakeShadow " + Quoted(names(depth)) + " " + Quoted(names(map)) + "\n";
          };
          maps.push_back(map);
        }
        Job& j = NewJob(p, "", frame, "", ".rib");
        const std::string image = Out(p.name, "", frame, p.ImageExtension());
        j.inputs.insert(j.inputs.end(), maps.begin(), maps.end());
        j.outputs = {image};
        j.recipe = [&f, p, j, image, maps, surface = Surface(p)](const OutputNames& names) {
          std::string lights;
          for (size_t i = 0, m = 0; i < f.lights.size(); ++i) {
            const Light& l = f.lights[i];
            if (l.Environment()) continue;
            const std::string& shadowMap = maps[m++];
            // shadowspot falls off as 1/d^2 and with the beam: scaled to
            // shLight's intensity at the light's target, no beam falloff.
            const double d2 = glm::dot(l.to - l.from, l.to - l.from);
            lights += "LightSource \"shadowspot\" " + std::to_string(i + 1) + " \"float intensity\" [" +
                      Num(l.intensity * d2) + "] \"color lightcolor\" " + Triple(l.color) + " \"point from\" " +
                      Triple(l.from) + " \"point to\" " + Triple(l.to) + " \"float coneangle\" [" +
                      Radians(l.coneAngle) + "] \"float conedeltaangle\" [" + Radians(0.5f) +
                      "] \"float beamdistribution\" [0] \"string shadowname\" [" + Quoted(shadowMap) +
                      "] \"float samples\" [" + Num(p.samples) + "] \"float bias\" [" + Num(p.bias) + "]\n";
          }
          return Header(f, j, SceneView(f), p.shadingRate) + BeautyDisplay(names(image), p) + "WorldBegin\n" + lights +
                 surface + Geometry(f, j.frame) + kEnd;
        };
        break;
      }
      case PassKind::AreaLight: {
        Job& j = NewJob(p, "", frame, "", ".rib");
        const std::string image = Out(p.name, "", frame, p.ImageExtension());
        j.outputs = {image};
        j.recipe = [&f, p, j, image, surface = Surface(p)](const OutputNames& names) {
          // Each light as a disk of its radius facing its target, emitting
          // (an AreaLightSource's geometry follows it in its attribute block),
          // its samples shadowed by rays. arealight falls off as 1/d^2 like
          // a point light: scaled, as shadowspot is, to shLight's intensity
          // at the light's target (unscaled, the thesis scenes' ground came
          // out about 1/900 as bright as the other techniques').
          std::string lights;
          for (size_t i = 0; i < f.lights.size(); ++i) {
            const Light& l = f.lights[i];
            if (l.Environment()) continue;
            const double d2 = glm::dot(l.to - l.from, l.to - l.from);
            lights += "AttributeBegin\nConcatTransform " + RibMatrix(LightToWorld(l)) + "\nAreaLightSource \"arealight\" " +
                      std::to_string(i + 1) + " \"float intensity\" [" + Num(l.intensity * d2) + "] \"color lightcolor\" " +
                      Triple(l.color) + "\nAttribute \"light\" \"integer nsamples\" [" + Num(p.samples) +
                      "] \"string shadows\" [\"on\"]\nAttribute \"visibility\" \"integer camera\" [0]\nDisk 0 " + Num(l.radius) +
                      " 360\nAttributeEnd\nIlluminate " + std::to_string(i + 1) + " 1\n";
          }
          return Header(f, j, SceneView(f), p.shadingRate) + BeautyDisplay(names(image), p) + "WorldBegin\n" + lights +
                 kRayVisible + surface + Geometry(f, j.frame) + kEnd;
        };
        break;
      }
    }
  }

  // --- shpass3: SH light sources.
  // The light's SH (and sun) as its jobs need them, computed once per
  // light. The pass file was checked when read, so a failure here means the
  // map changed since: the job's RIB then has no coefficients, and shrender
  // fails on it naming the count.
  const EnvironmentLighting& Lighting(const Light& l) {
    auto it = lighting_.find(l.name);
    if (it == lighting_.end()) {
      auto computed = LightFromEnvironment(f_, l);
      it = lighting_.emplace(l.name, computed ? *computed : EnvironmentLighting{}).first;
    }
    return it->second;
  }
  std::map<std::string, EnvironmentLighting> lighting_;

  std::string Surface(const Pass& p) const { return "Surface " + Quoted(p.surface.empty() ? f_.surface : p.surface) + "\n"; }

  const PassFile& f_;
  int first_, last_;
  std::vector<Job> jobs_;
};

}  // namespace

std::string Job::Label() const {
  std::string s = pass;
  if (!light.empty()) s += " " + light;
  if (!step.empty()) s += " " + step;
  return s + " frame " + std::to_string(frame);
}

std::vector<Job> MakeJobs(const PassFile& file, int first, int last) { return Builder(file, first, last).Build(); }

}  // namespace shl::shpass
