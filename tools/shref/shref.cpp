// shref MESH... -o OUT.exr: the path-traced reference of the examples'
// quality figures (issue 14): per pixel of a camera, the direct light at the
// first hit, Monte Carlo with many samples, no SH. The value is irradiance,
// E = integral of L(w) V(w) max(n.w, 0) dw over the environment map plus
// I V(l) max(n.l, 0) per distant light: the quantity shbake --transfer
// diffuse + shrelight give as `irradiance`, so ptcview's EXR of that channel
// and this image compare pixel by pixel (shdiff). Modes:
//   direct      shadowed direct light (the reference)
//   unshadowed  the same without visibility (what SH without shadows gives)
//   ao          ambient occlusion (cosine-weighted unblocked fraction) times
//               the unshadowed irradiance: the AO baseline of thesis 6.4/6.5
// Environment samples are drawn by multiple importance sampling (one sample
// from a 50/50 mixture of the map's luminance and the cosine lobe, balance
// heuristic), so a small bright sun and a wide sky both converge. Each pixel
// has its own random stream: the image does not depend on the thread count.
// Alpha is 1 where a surface was hit and 0 on the background.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/relight.h"
#include "ptc/ptccamera.h"
#include "ptc/ptcfile.h"
#include "raytrace/mesh.h"
#include "raytrace/scene.h"
#include "tools/common/cameraoptions.h"
#include "tools/common/toolmain.h"
#include "tools/shref/envsampler.h"
#include "util/imageio.h"
#include "util/parallel.h"
#include "util/progress.h"
#include "util/random.h"

using namespace shl;

namespace {

enum class Mode { Direct, Unshadowed, Ao };

struct Shading {
  const Scene* scene = nullptr;
  const EnvSampler* env = nullptr;
  std::vector<LightSpec> lights;  // distant lights only
  Mode mode = Mode::Direct;
  int samples = 256;
  float bias = 1e-3f;
};

DVec3 CosineSample(const DVec3& n, double u1, double u2) {
  const double r = std::sqrt(u1), phi = 2 * kPi * u2;
  Vec3 t, b;
  OrthonormalTangents(Vec3(n), t, b);
  return glm::normalize(DVec3(t) * (r * std::cos(phi)) + DVec3(b) * (r * std::sin(phi)) +
                        n * std::sqrt(std::max(0.0, 1 - u1)));
}

bool Blocked(const Scene& scene, const DVec3& p, const DVec3& ng, const DVec3& w, float bias) {
  // Start on the side of the surface the ray leaves towards.
  const DVec3 o = p + ng * (glm::dot(ng, w) >= 0 ? double(bias) : -double(bias));
  Ray ray(Vec3(o), Vec3(w), 0.f, std::numeric_limits<float>::infinity());
  return scene.Occluded(ray);
}

// Irradiance at p (shading normal n, geometric normal ng).
Vec3 Irradiance(const Shading& s, const DVec3& p, const DVec3& n, const DVec3& ng, SplitMix64& rng) {
  DVec3 sum(0);
  double unblocked = 0;
  if (s.env) {
    // Half the samples from each strategy, each stratified in its first
    // dimension: the map's CDF (so a small sun gets its expected share of
    // samples in every pixel, not a Poisson number of them) and the cosine
    // lobe's radius.
    const int half = std::max(1, s.samples / 2);
    for (int i = 0; i < s.samples; ++i) {
      const double stratum = (double(i / 2) + rng.Uniform()) / half;
      DVec3 w;
      if (i % 2 == 0) {
        w = CosineSample(n, std::min(stratum, 1.0), rng.Uniform());
      } else {
        double pdf;
        w = s.env->Sample(std::min(stratum, 1.0), rng.Uniform(), rng.Uniform(), pdf);
      }
      const double cosine = glm::dot(n, w);
      if (cosine <= 0) continue;
      const double pdf = 0.5 * cosine / kPi + 0.5 * s.env->Pdf(w);
      if (s.mode == Mode::Direct && Blocked(*s.scene, p, ng, w, s.bias)) continue;
      sum += DVec3(s.env->Radiance(w)) * (cosine / pdf);
    }
    sum /= double(s.samples);
  }
  if (s.mode == Mode::Ao) {
    // The cosine-weighted unblocked fraction, on its own stream of rays.
    for (int i = 0; i < s.samples; ++i) {
      const double stratum = (i + rng.Uniform()) / s.samples;
      unblocked += Blocked(*s.scene, p, ng, CosineSample(n, stratum, rng.Uniform()), s.bias) ? 0 : 1;
    }
    sum *= unblocked / s.samples;
  }
  for (const LightSpec& l : s.lights) {
    const DVec3 d = glm::normalize(DVec3(l.direction));
    const double cosine = glm::dot(n, d);
    if (cosine <= 0) continue;
    if (s.mode == Mode::Direct && Blocked(*s.scene, p, ng, d, s.bias)) continue;
    sum += DVec3(l.intensity * cosine);  // AO mode: unshadowed (the AO factor is for the environment)
  }
  return Vec3(sum);
}

}  // namespace

int main(int argc, char** argv) {
  Tool tool("shref", "Path-traced reference: direct light from an environment map and distant lights, no SH");
  std::vector<std::string> meshes, lightArgs;
  std::string output, cameraCloud, envPath, layoutName = "thesis", mapUp = "z", modeName = "direct";
  CameraOptions view;
  Shading shading;
  uint64_t seed = 1;
  auto& app = tool.app();
  app.add_option("meshes", meshes, "OBJ or PLY meshes (shaded and occluding)")->required();
  app.add_option("-o,--output", output, "image to write (.exr for values; RGB irradiance, alpha coverage)")->required();
  app.add_option("--camera-from", cameraCloud, "use the bake camera of this point cloud (as ptcview does)");
  view.AddTo(app, "camera");
  app.add_option("--env", envPath, "lat-long HDR environment map");
  app.add_option("--layout", layoutName, "lat-long layout of the map, as shrelight: thesis | blender")->capture_default_str();
  app.add_option("--map-up", mapUp, "the world's up axis for the map, as shrelight: z | y")->capture_default_str();
  app.add_option("--light,-l", lightArgs, "dir:x,y,z[:intensity] distant light (towards the light), several summed");
  app.add_option("--mode", modeName, "direct | unshadowed | ao (ambient occlusion times unshadowed irradiance)")
      ->capture_default_str();
  app.add_option("--samples,-n", shading.samples, "environment samples per pixel")
      ->capture_default_str()->check(InRange(1, 1 << 20));
  app.add_option("--bias", shading.bias, "shadow-ray offset along the geometric normal, world units")
      ->capture_default_str()->check(Positive());
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  return tool.Run(argc, argv, [&] {
    shading.mode = modeName == "direct"       ? Mode::Direct
                   : modeName == "unshadowed" ? Mode::Unshadowed
                   : modeName == "ao"         ? Mode::Ao
                                              : throw UsageError("--mode: '" + modeName + "' is not one of direct, unshadowed, ao");
    if (mapUp != "z" && mapUp != "y") throw UsageError("--map-up: '" + mapUp + "' is not one of z, y");
    const LatLongLayout layout = RequireOption(ParseLatLongLayout(layoutName));
    for (const std::string& text : lightArgs) {
      LightSpec l = RequireOption(ParseLight(text));
      if (l.kind != LightSpec::Kind::Directional) throw UsageError("--light " + text + ": only dir: lights (use --env for maps)");
      shading.lights.push_back(l);
    }
    if (envPath.empty() && shading.lights.empty()) throw UsageError("give --env MAP and/or --light dir:...");
    if (shading.mode == Mode::Ao && envPath.empty()) throw UsageError("--mode ao needs --env");

    PtcCamera cam;
    if (!cameraCloud.empty()) {
      if (view.Given()) throw UsageError("--camera-from excludes --look-from");
      PtcReader reader = Require(PtcReader::Open(cameraCloud));
      const PtcHeader& h = reader.header();
      if (!(h.format[0] > 0 && h.format[1] > 0)) throw ToolError(cameraCloud + ": the cloud has no camera");
      cam = Require(PtcCamera::FromHeader(h));
    } else {
      if (!view.Given()) throw UsageError("give --look-from and --look-at, or --camera-from CLOUD");
      cam = view.Parse().Camera();
    }
    if (int64_t(cam.width) * cam.height > (int64_t(1) << 26)) throw UsageError("the image is more than 64 Mpixels");

    std::optional<EnvSampler> env;
    if (!envPath.empty()) env = Require(EnvSampler::Load(envPath, layout, mapUp == "y"));
    shading.env = env ? &*env : nullptr;

    // One mesh of everything, for the shading normals; the scene traces it.
    TriangleMesh all;
    for (const std::string& m : meshes) {
      TriangleMesh part = Require(LoadMesh(m));
      if (part.normals.size() != part.positions.size()) ComputeVertexNormals(part);
      all.Append(part);
    }
    Scene scene;
    Require(scene.AddMesh(all, "meshes").status());
    Require(scene.Commit());
    shading.scene = &scene;

    Image img(cam.width, cam.height, 4, 0.f);
    ProgressBar bar("shref", uint64_t(cam.height), tool.quiet() ? ProgressBar::Mode::Never : ProgressBar::Mode::Auto);
    ParallelFor(0, cam.height, 1, [&](int64_t y0, int64_t y1) {
      for (int64_t y = y0; y < y1; ++y) {
        for (int x = 0; x < cam.width; ++x) {
          DVec3 o, d;
          if (!cam.Ray(x + 0.5, y + 0.5, o, d)) continue;
          const Hit hit = scene.Intersect(Ray(Vec3(o), Vec3(d), 0.f, std::numeric_limits<float>::infinity()));
          if (!hit.Valid()) continue;
          const DVec3 p = o + d * double(hit.t);
          // Shading normal: the vertex normals at the hit's barycentrics.
          const uint32_t* tri = &all.indices[3 * size_t(hit.primitive)];
          const DVec3 a(all.positions[tri[0]]), b(all.positions[tri[1]]), c(all.positions[tri[2]]);
          const DVec3 cr = glm::cross(b - a, c - a);
          const double area2 = glm::dot(cr, cr);
          DVec3 n = glm::normalize(cr);
          if (area2 > 0) {
            const double wb = glm::dot(glm::cross(p - a, c - a), cr) / area2;
            const double wc = glm::dot(glm::cross(b - a, p - a), cr) / area2;
            const DVec3 ni = (1 - wb - wc) * DVec3(all.normals[tri[0]]) + wb * DVec3(all.normals[tri[1]]) +
                             wc * DVec3(all.normals[tri[2]]);
            if (glm::length(ni) > 0) n = glm::normalize(ni);
          }
          const DVec3 ng = glm::normalize(cr);
          SplitMix64 rng{seed * 0x9E3779B97F4A7C15ull + uint64_t(y) * uint64_t(cam.width) + uint64_t(x)};
          const Vec3 e = Irradiance(shading, p, n, ng, rng);
          float* px = img.At(x, int(y));
          px[0] = e.x, px[1] = e.y, px[2] = e.z, px[3] = 1;
        }
        bar.Update();
      }
    });
    bar.Done();
    WriteOptions wo;
    wo.srgbEncode = true;
    Require(WriteImage(output, img, wo));
    tool.Summary("shref: %s: %d x %d, %s, %d samples per pixel\n", output.c_str(), cam.width, cam.height,
                 modeName.c_str(), shading.samples);
    return 0;
  });
}
