#include "renderer/reyes/renderer.h"
#include "renderer/reyes/levelofdetail.h"  // --- sweep

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "pointbased/pointbased.h"
#include "renderer/reyes/arealight.h"
#include "renderer/reyes/bicubic.h"
#include "renderer/reyes/blobby.h"
#include "renderer/reyes/curves.h"
#include "renderer/reyes/hider.h"
#include "renderer/reyes/imager.h"
#include "renderer/reyes/meshvertices.h"
#include "renderer/reyes/motion.h"
#include "renderer/reyes/nupatch.h"
#include "renderer/reyes/patch.h"
#include "renderer/reyes/points.h"
#include "renderer/reyes/polygon.h"
#include "renderer/reyes/patchorder.h"
#include "renderer/reyes/polygonmesh.h"
#include "renderer/reyes/quadric.h"
#include "renderer/reyes/query.h"
#include "renderer/reyes/rayinstances.h"
#include "renderer/reyes/raytracing.h"
#include "renderer/reyes/stats.h"
#include "renderer/reyes/subdiv.h"
#include "renderer/reyes/teapot.h"
#include "renderer/reyes/traceshadeops.h"
#include "renderer/sl/bake3d.h"
#include "renderer/sl/compiler.h"
#include "shadeops/host/shadeophost.h"
#include "util/texturestats.h"

namespace shl::reyes {
namespace {

// The surface of primitives without a Surface (or whose shader is missing):
// RISpec's defaultsurface, lit by the eye.
constexpr const char* kDefaultSurface = R"(
surface defaultsurface(float Kd = .8, Ka = .2)
{
    float d = normalize(I) . normalize(N);
    Oi = Os;
    Ci = Os * Cs * (Ka + Kd * d * d);
}
)";

// Pixels a frame may have (its images are held in memory as 5 floats each).
constexpr int64_t kMaxPixels = int64_t(1) << 26;
// Samples a bucket may hold (about 40 bytes each, per worker thread).
constexpr int64_t kMaxBucketSamples = int64_t(1) << 22;

// A RIB number in a message, as short as it reads (%g).
std::string NumberText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

int ValuesPerElement(sl::BaseType t) {
  if (sl::IsTriple(t)) return 3;
  if (t == sl::BaseType::Matrix) return 16;
  return 1;
}

}  // namespace

struct Renderer::State {
  Options options;
  Options frameOptions;  // saved at FrameBegin, restored at FrameEnd
  std::vector<Attributes> attributes{Attributes{}};
  std::shared_ptr<const Attributes> shared;  // snapshot of attributes.back(), null when stale
  std::vector<Xform> transforms{Xform{}};    // cameraFromObject (before WorldBegin: cameraFromWorld so far)
  std::vector<size_t> attributeDepth;        // transforms.size() at each AttributeBegin
  bool inWorld = false;
  int frame = 0;
  FrameShading shading;
  std::vector<std::unique_ptr<Primitive>> prims;
  std::map<std::string, int> lightHandles;
  std::set<std::string> warned;
  sl::ShaderLibrary library;
  // --- hider: motion blocks; the current transform's motion, a stack beside transforms
  struct MotionBlock {
    bool open = false;
    bool valid = true;  // finite, increasing times
    std::vector<float> times;
    Xform base;                  // the current transform at MotionBegin
    bool replace = false;        // the block's requests replace it (Transform, Identity)
    std::vector<Xform> keys;     // the current transform at each time
    std::vector<std::unique_ptr<Primitive>> prims;  // deformation: the primitive at each time
  } motionBlock;
  std::vector<std::shared_ptr<const MotionKeys>> motionStack{nullptr};
  std::shared_ptr<const MotionKeys> cameraMotion;  // of the camera transform, at WorldBegin
  explicit State(const std::string& standard) : library(standard) {}
  // --- shade: DSO and RslPlugin shadeops, found on the shader search path
  std::unique_ptr<shadeop::PluginHost> plugins;
  // --- sweep: lights declared before WorldBegin (Aqsis' features/archives/
  // bike.rib puts its lights between FrameBegin and WorldBegin, and Aqsis
  // lights the world with them): how many of shading.lights they are and
  // their handles, restored at WorldEnd for the next world.
  size_t preWorldLights = 0;
  std::map<std::string, int> preWorldHandles;
};

Renderer::Renderer(RendererConfig config) : config_(std::move(config)), st_(std::make_unique<State>(config_.standardShaderPath)) {
  st_->library.SetWriteSlx(false);  // never write into the shader directories
  st_->library.SetSearchPath((config_.ribDir.empty() ? std::string(".") : config_.ribDir) + ":@");
  ApplyOptionOverrides(Overrides::SearchPaths);
  auto prog = sl::CompileShader("defaultsurface.sl", kDefaultSurface);
  CHECK_MSG(prog.has_value(), prog.has_value() ? "" : prog.message());
  st_->shading.defaultSurface = std::make_shared<const sl::Program>(std::move(*prog));
}

Renderer::~Renderer() = default;

void Renderer::Warn(const std::string& message) {
  if (st_->warned.insert(message).second) Report(Severity::Warning, Where(), message);
}

void Renderer::Fail(const std::string& message) {
  Report(Severity::Error, Where(), message);
  if (result_.ok()) result_ = MakeError(Where(), message);
}

void Renderer::Unsupported(const char* request) { Warn(std::string(request) + ": not supported yet, ignored"); }
// Geometry "teapot" is Newell's 32 patches (teapot.h), each made as
// Patch "bicubic" "P" [16 points] with Basis "bezier" 3 "bezier" 3 would
// make it in the current attributes and transform; the RIB's own Basis is
// left as it is. Constant parameters ("constant color Cs") go to every
// patch; other storage classes have no meaning for it and are ignored.
void Renderer::Geometry(std::string_view type, const ri::ParamList& params) {
  if (type != "teapot")
    return Warn("Geometry \"" + std::string(type) +
                "\": no built-in geometry of that name (shrender has \"teapot\"), ignored");
  Attributes bezier = *SharedAttributes();
  bezier.uBasis = bezier.vBasis = ri::Matrix{-1, 3, -3, 1, 3, -6, 3, 0, -3, 3, 0, 0, 1, 0, 0, 0};
  bezier.uStep = bezier.vStep = 3;
  ri::ParamList patch;
  patch.Add("P", ri::Declaration{ri::StorageClass::Vertex, ri::ParamType::Point});
  for (const ri::Param& p : params) {
    if (p.decl.storage == ri::StorageClass::Constant && !p.untyped && p.name != "P" && p.name != "Pw")
      patch.params.push_back(p);
    else
      Warn("Geometry \"teapot\": parameter \"" + p.name + "\" ignored (only constant ones apply)");
  }
  for (const auto& indices : kTeapotPatches) {
    // P is params[0]; the constant parameters were added after it.
    std::vector<float>& P = patch.params[0].floats;
    P.clear();
    for (int i : indices) P.insert(P.end(), kTeapotPoints[i].begin(), kTeapotPoints[i].end());
    PatchMeshResult r = MakePatchMesh("bicubic", 4, "nonperiodic", 4, "nonperiodic", patch, bezier);
    if (!r.error.empty()) return Warn("Geometry \"teapot\": " + r.error + ", skipped");
    for (auto& p : r.patches) AddPrimitive(std::move(p));
  }
}

Attributes& Renderer::MutableAttributes() {
  st_->shared.reset();
  return st_->attributes.back();
}

std::shared_ptr<const Attributes> Renderer::SharedAttributes() {
  if (!st_->shared) st_->shared = std::make_shared<const Attributes>(st_->attributes.back());
  return st_->shared;
}

// Structure ---------------------------------------------------------------

void Renderer::FrameBegin(int frame) {
  st_->frame = frame;
  inFrameBlock_ = true;
  frameEndOfFrame_ = endOfFrame_;
  st_->frameOptions = st_->options;
  st_->attributes.push_back(st_->attributes.back());
  st_->transforms.push_back(st_->transforms.back());
  st_->motionStack.push_back(st_->motionStack.back());
  st_->shared.reset();
}

void Renderer::FrameEnd() {
  inFrameBlock_ = false;
  endOfFrame_ = frameEndOfFrame_;  // an option set in a frame ends with it
  st_->options = st_->frameOptions;
  if (st_->attributes.size() > 1) st_->attributes.pop_back();
  if (st_->transforms.size() > 1) st_->transforms.pop_back();
  if (st_->motionStack.size() > 1) st_->motionStack.pop_back();
  st_->shared.reset();
}

void Renderer::WorldBegin() {
  ApplyOptionOverrides(Overrides::AllButSearchPaths);
  st_->inWorld = true;
  st_->options.cameraFromWorld = st_->transforms.back();
  auto defaultSurface = std::move(st_->shading.defaultSurface);
  auto preWorldLights = std::move(st_->shading.lights);  // outside a world: those declared before it
  st_->shading = FrameShading{};
  st_->shading.cameraFromWorld = st_->options.cameraFromWorld;
  st_->shading.defaultSurface = std::move(defaultSurface);
  st_->shading.lights = std::move(preWorldLights);
  st_->preWorldLights = st_->shading.lights.size();
  st_->preWorldHandles = st_->lightHandles;
  st_->shading.spaces["world"] = st_->options.cameraFromWorld;
  st_->shading.spaces["camera"] = Xform{};
  st_->prims.clear();
  st_->attributes.push_back(st_->attributes.back());  // with the lights turned on before it
  st_->transforms.push_back(st_->options.cameraFromWorld);
  st_->cameraMotion = st_->motionStack.back();  // a moving camera moves everything
  st_->motionStack.push_back(st_->cameraMotion);
  st_->shared.reset();
}

void Renderer::WorldEnd() {
  RenderWorld();
  st_->prims.clear();
  st_->shading.lights.erase(st_->shading.lights.begin() + ptrdiff_t(st_->preWorldLights), st_->shading.lights.end());
  st_->lightHandles = st_->preWorldHandles;
  st_->inWorld = false;
  if (st_->attributes.size() > 1) st_->attributes.pop_back();
  if (st_->transforms.size() > 1) st_->transforms.pop_back();
  if (st_->motionStack.size() > 1) st_->motionStack.pop_back();
  st_->shared.reset();
}

void Renderer::RenderWorld() {
  if (FrameSkipped()) {
    ++skippedFrames_;
    sl::BakeRegistry::Global().Discard();
    parseStart_ = std::chrono::steady_clock::now();
    return;
  }
  if (!result_.ok() || (config_.frameAllowed && !config_.frameAllowed())) {
    if (result_.ok()) result_ = MakeError(Where(), "frame " + std::to_string(st_->frame) + " not rendered: the RIB has errors");
    sl::BakeRegistry::Global().Discard();
    return;
  }
  Options o = st_->options;
  if (config_.xRes > 0) o.xRes = config_.xRes, o.yRes = config_.yRes;
  if (config_.cropSet) std::copy(config_.crop, config_.crop + 4, o.crop);
  std::vector<DisplayTarget> displays;
  for (const DisplaySpec& d : o.displays) displays.push_back({DisplayPath(d, config_.ribDir.empty() ? "." : config_.ribDir), d});
  if (displays.empty()) {
    DisplaySpec d{"ri.png", "framebuffer", "rgba", {}, false, {}, false, {}};
    displays.push_back({DisplayPath(d, config_.ribDir.empty() ? "." : config_.ribDir), d});
  }
  // The override is for looking at a frame: the depth maps of shadow
  // passes keep their names, which the frames after them read.
  if (!config_.displayOverride.empty() && displays[0].spec.type != "zfile" && displays[0].spec.type != "shadow")
    displays[0].path = config_.displayOverride;
  for (DisplayTarget& d : displays) d.fullFloat = config_.exrFullFloat;
  if (!config_.outputDir.empty())
    for (DisplayTarget& d : displays)
      if (std::filesystem::path(d.path).is_relative()) {
        const std::filesystem::path p = std::filesystem::path(config_.outputDir) / d.path;
        std::error_code ec;  // a folder that cannot be made fails at the write, naming the file
        std::filesystem::create_directories(p.parent_path(), ec);
        d.path = p.string();
      }
  const reyes::Camera camera(o);
  if (int64_t(camera.Width()) * camera.Height() > kMaxPixels) {
    sl::BakeRegistry::Global().Discard();
    return Fail("the frame has " + std::to_string(int64_t(camera.Width()) * camera.Height()) +
                " pixels to render, more than the limit of " + std::to_string(kMaxPixels));
  }
  // Each bucket holds the samples of its pixels and of the filter's margin.
  float filterX = o.filter.xWidth, filterY = o.filter.yWidth;  // the widest, displays' own filters too
  for (const reyes::PixelFilter& f : OwnDisplayFilters(o)) filterX = std::max(filterX, f.xWidth), filterY = std::max(filterY, f.yWidth);
  const int64_t bucketSamples =
      int64_t(o.bucketSize[0] + 2 * int(std::ceil(filterX * 0.5f))) *
      (o.bucketSize[1] + 2 * int(std::ceil(filterY * 0.5f))) * o.xSamples * o.ySamples;
  if (bucketSamples > kMaxBucketSamples) {
    sl::BakeRegistry::Global().Discard();
    return Fail("PixelSamples, PixelFilter widths and bucket size ask for " + std::to_string(bucketSamples) +
                " samples per bucket, more than the limit of " + std::to_string(kMaxBucketSamples));
  }
  st_->shading.aovs = FrameAovs(displays);
  FrameImage image;
  RenderStats stats;
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  // --- shade: what option() reads, screen/raster/NDC, plugins for DSO shadeops
  st_->shading.options = o;
  AddCameraSpaces(camera, st_->shading.spaces);
  if (!st_->plugins) st_->plugins = std::make_unique<shadeop::PluginHost>();
  st_->plugins->SetSearchPath(st_->library.SearchPath());
  st_->shading.plugins = st_->plugins.get();
  if (config_.progress)
    stats.progress = [this, frame = st_->frame](int64_t done, int64_t total) { config_.progress(frame, done, total); };
  PrepareProcedurals();  // --- lazyproc: expanded now in frames that trace rays
  // --- area: the area lights' surfaces, before the hider frees their geometry.
  // Their primitives are found among the frame's own, not recorded as they
  // arrive: the keys of a motion block are merged or dropped later.
  for (Light& light : st_->shading.lights) light.geometry.clear();
  for (const auto& p : st_->prims)
    if (p->attributes && p->attributes->areaLight >= 0)
      st_->shading.lights[size_t(p->attributes->areaLight)].geometry.push_back(p.get());
  st_->shading.areaLights.assign(st_->shading.lights.size(), nullptr);
  for (size_t l = 0; l < st_->shading.lights.size(); ++l)
    if (const Light& light = st_->shading.lights[l]; light.area) {
      st_->shading.areaLights[l] = AreaLightSurface::Build(light);
      if (!st_->shading.areaLights[l])
        Warn("AreaLightSource \"" + (light.shader.program ? light.shader.program->name : std::string("?")) +
             "\" (handle \"" + light.handle + "\"): no geometry with area follows it, so it gives no light");
    }
  // --- ray: the ray-tracing scene, before the hider frees the primitives
  st_->shading.rays.reset();
  if (FrameTraces(st_->prims, st_->shading.lights) || FrameTracesShadows(st_->prims, st_->shading.lights)) {
    // --- raykinds: hit shading reads s, t, u, v from the triangles' vertices (FrameShadesHits)
    auto rays = RayScene::Build(st_->prims, o.shutter[0], o.shutter[1],
                                RayDisplacement{&camera, &st_->shading, FrameShadesHits(st_->prims, st_->shading.lights)});
    if (!rays) {
      sl::BakeRegistry::Global().Discard();
      return Fail("ray tracing: " + rays.message());
    }
    st_->shading.rays = *rays;
    if (const RayScene& r = **rays; r.displacementErrors > 0)  // --- area
      Warn(std::to_string(r.displacementErrors) + " piece(s) traced undisplaced: " + r.firstDisplacementError);
  }
  const TextureCacheStats texturesBefore = TextureCacheStatistics();  // --- features
  const sl::Texture3dFrame texture3dFrame;  // --- relight: texture3d checks each file once per frame
  RenderFrame(o, st_->shading, st_->prims, image, stats);
  if (o.imager && image.width > 0 && image.height > 0)
    if (Status s = RunImager(*o.imager, st_->shading, image); !s.ok()) Fail("Imager: " + s.message());
  const auto rendered = Clock::now();
  if (stats.eyeSplitDrops > 0)
    Warn(std::to_string(stats.eyeSplitDrops.load()) + " piece(s) of geometry crossing the eye plane dropped after " +
         std::to_string(o.eyeSplits) + " eye splits");
  if (stats.splitDrops > 0)
    Warn(std::to_string(stats.splitDrops.load()) + " time(s) a primitive split into more than " +
         std::to_string(1 << 16) + " pieces in one bucket; the rest of it there dropped");
  if (stats.degenerate > 0)
    Warn(std::to_string(stats.degenerate.load()) + " primitive(s) with NaN or infinite points skipped");
  FrameReport report;
  report.frame = st_->frame;
  report.primitives = int64_t(st_->prims.size());
  report.grids = stats.grids;
  report.micropolygons = stats.micropolygons;
  report.splits = stats.splits;
  report.culled = stats.culled;
  report.occluded = stats.occluded;
  report.renderSeconds = std::chrono::duration<double>(rendered - start).count();
  if (image.width == 0 || image.height == 0) {
    sl::BakeRegistry::Global().Discard();
    Fail("the crop window leaves no pixels to render");
  } else if (config_.sandboxed) {
    sl::BakeRegistry::Global().Discard();
  } else if (Status s = o.hiderNull ? Status{} : WriteDisplays(displays, o, image, st_->shading.aovs, &report.written);
             !s.ok()) {
    sl::BakeRegistry::Global().Discard();
    Fail(s.message());
  } else if (Status b = sl::BakeRegistry::Global().Flush(); !b.ok()) {
    // bake3d() files of the frame are written once, at its end.
    Fail(b.message());
  }
  // A shader that failed while running was reported where it failed; the
  // image, written without its grids, is not the frame asked for (exit 1).
  if (stats.shadingErrors > 0 && result_.ok())
    result_ = MakeError(Where(), std::to_string(stats.shadingErrors.load()) + " grid(s) left unshaded by shader errors");
  report.writeSeconds = std::chrono::duration<double>(Clock::now() - rendered).count();
  CollectPhaseTimes(stats, report.stats);
  report.stats.parseSeconds = std::chrono::duration<double>(start - parseStart_).count();
  if (st_->shading.rays) {  // --- ray
    report.stats.rayBuildSeconds = st_->shading.rays->buildSeconds;
    report.stats.rayTriangles = int64_t(st_->shading.rays->scene().TriangleCount());
    report.stats.rayBytes = st_->shading.rays->MemoryBytes();  // --- raykinds: with the hit parameters
    report.stats.rays = st_->shading.rays->raysTraced.load();
    report.stats.rayInstances = st_->shading.rays->instancing.instances;  // --- visinst
    report.stats.rayPrototypes = st_->shading.rays->instancing.prototypes;
  }
  st_->shading.rays.reset();
  // Point clouds read by point-based occlusion this frame: the next frame
  // of a sequence reads its own (or this one again, at little cost).
  pointbased::ForgetSurfelClouds();
  if (const TextureCacheStats t = TextureCacheStatistics(); t.filesOpened > 0) {  // --- features
    report.stats.textureFiles = t.filesOpened - texturesBefore.filesOpened;
    report.stats.textureTiles = t.tilesRead - texturesBefore.tilesRead;
    report.stats.textureBytesRead = t.bytesRead - texturesBefore.bytesRead;
    report.stats.textureSeconds = t.ioSeconds - texturesBefore.ioSeconds;
    report.stats.textureMemory = t.memoryBytes;
  }
  report.stats.renderSeconds = report.renderSeconds, report.stats.writeSeconds = report.writeSeconds;
  report.stats.peakBytes = PeakResidentBytes();
  report.stats.endOfFrame = endOfFrame_;
  frames_.push_back(std::move(report));
  parseStart_ = Clock::now();
}

void Renderer::AttributeBegin() {
  st_->attributes.push_back(st_->attributes.back());
  st_->transforms.push_back(st_->transforms.back());
  st_->motionStack.push_back(st_->motionStack.back());
}

void Renderer::AttributeEnd() {
  if (st_->attributes.size() > 1) st_->attributes.pop_back();
  if (st_->transforms.size() > 1) st_->transforms.pop_back();
  if (st_->motionStack.size() > 1) st_->motionStack.pop_back();
  st_->shared.reset();
}

void Renderer::TransformBegin() {
  st_->transforms.push_back(st_->transforms.back());
  st_->motionStack.push_back(st_->motionStack.back());
}
void Renderer::TransformEnd() {
  if (st_->transforms.size() > 1) st_->transforms.pop_back();
  if (st_->motionStack.size() > 1) st_->motionStack.pop_back();
}

// Options -------------------------------------------------------------------

void Renderer::Format(int x, int y, float aspect) {
  if (x <= 0 || y <= 0 || int64_t(x) * y > kMaxPixels) {
    Fail("Format " + std::to_string(x) + " " + std::to_string(y) + ": resolution must be positive and at most " +
         std::to_string(kMaxPixels) + " pixels");
    return;
  }
  st_->options.xRes = x, st_->options.yRes = y;
  st_->options.pixelAspect = aspect > 0 ? aspect : 1;
}
void Renderer::FrameAspectRatio(float aspect) {
  if (aspect > 0) st_->options.frameAspect = aspect;
}
void Renderer::ScreenWindow(float l, float r, float b, float t) {
  if (l == r || b == t) return Warn("ScreenWindow: empty window ignored");
  auto& o = st_->options;
  o.screenWindowSet = true;
  o.screen[0] = l, o.screen[1] = r, o.screen[2] = b, o.screen[3] = t;
}
void Renderer::CropWindow(float x0, float x1, float y0, float y1) {
  auto& c = st_->options.crop;
  c[0] = std::clamp(x0, 0.f, 1.f), c[1] = std::clamp(x1, 0.f, 1.f);
  c[2] = std::clamp(y0, 0.f, 1.f), c[3] = std::clamp(y1, 0.f, 1.f);
}
void Renderer::Projection(std::string_view name, const ri::ParamList& params) {
  auto& o = st_->options;
  if (name == "perspective") {
    o.perspective = true;
    o.fov = params.GetFloat("fov", 90);
    if (!(o.fov > 0 && o.fov < 180)) {
      // 0 sees nothing, 180 and beyond would mirror the image: as other renderers, the default.
      Warn("Projection \"perspective\": \"fov\" " + NumberText(o.fov) + " is not between 0 and 180, using 90");
      o.fov = 90;
    }
  } else if (name == "orthographic") {
    o.perspective = false;
  } else {
    Warn("Projection \"" + std::string(name) + "\": unknown projection, using orthographic");
    o.perspective = false;
  }
  // RISpec: the current transformation is reset; what follows is the camera transform.
  st_->transforms.back() = Xform{};
  st_->motionStack.back() = nullptr;
}
void Renderer::Clipping(float hither, float yon) {
  if (!(hither > 0) || !(yon > hither)) return Warn("Clipping: need 0 < hither < yon, ignored");
  st_->options.hither = hither, st_->options.yon = yon;
}
void Renderer::PixelSamples(float xs, float ys) {
  const int most = config_.maxPixelSamples > 0 ? std::min(config_.maxPixelSamples, 64) : 64;
  const int x = std::clamp(int(std::lround(xs)), 1, most), y = std::clamp(int(std::lround(ys)), 1, most);
  if (x != int(std::lround(xs)) || y != int(std::lround(ys)))
    Warn("PixelSamples: clamped to 1.." + std::to_string(most) + " per axis");
  st_->options.xSamples = x, st_->options.ySamples = y;
}
void Renderer::PixelFilter(std::string_view filter, float xw, float yw) {
  FilterFunc f = FindFilter(filter);
  if (!f) return Warn("PixelFilter \"" + std::string(filter) + "\": unknown filter, keeping " + st_->options.filter.name);
  if (!(xw > 0) || !(yw > 0) || xw > 64 || yw > 64) return Warn("PixelFilter: widths must be in (0, 64], ignored");
  st_->options.filter = reyes::PixelFilter{std::string(filter), f, xw, yw};
}
void Renderer::Exposure(float gain, float gamma) {
  if (!(gamma > 0)) return Warn("Exposure: gamma must be positive, ignored");
  st_->options.gain = gain, st_->options.gamma = gamma;
}
void Renderer::Quantize(std::string_view type, int one, int min, int max, float dither) {
  reyes::Quantize q{float(one), float(min), float(max), dither};
  if (min > max)
    return Warn("Quantize \"" + std::string(type) + "\": min " + std::to_string(min) + " is above max " +
                std::to_string(max) + ", ignored");
  if (type == "rgba") st_->options.colorQuantize = q;
  else if (type == "z") st_->options.depthQuantize = q;
  else if (!type.empty()) st_->options.aovQuantize[std::string(type)] = q;  // an output variable ("Cs")
  else Warn("Quantize: no type (rgba, z or an output variable's name), ignored");
}
void Renderer::Display(std::string_view name, std::string_view type, std::string_view mode,
                       const ri::ParamList& params) {
  DisplaySpec d;
  const bool add = !name.empty() && name[0] == '+';
  d.name = std::string(add ? name.substr(1) : name);
  d.type = std::string(type);
  d.mode = std::string(mode);
  if (const ri::Param* q = params.Find("quantize"); q && (q->ints.size() == 4 || q->floats.size() == 4)) {
    auto at = [&](int i) { return q->ints.size() == 4 ? float(q->ints[size_t(i)]) : q->floats[size_t(i)]; };
    d.quantize = reyes::Quantize{at(1), at(2), at(3), params.GetFloat("dither", 0.5f), at(0)};
    d.quantizeSet = !(at(2) > at(3));
    if (!d.quantizeSet) Warn("Display \"quantize\": min " + NumberText(at(2)) + " is above max " + NumberText(at(3)) + ", ignored");
  }
  static const std::set<std::string> kTypes = {"file", "tiff", "openexr", "exr", "png", "framebuffer",
                                               "zfile", "shadow", "null"};
  if (!kTypes.count(d.type)) Warn("Display \"" + d.type + "\": unknown display type, writing TIFF");
  d.append = params.GetFloat("append", 0) != 0;
  if (d.append && d.type != "zfile" && d.type != "shadow")
    Warn("Display \"append\": only zfile and shadow displays append views, ignored");
  if (!ParseDisplayChannels(d) || !ParseDisplayFilter(params, d)) return;
  if (!add) st_->options.displays.clear();
  st_->options.displays.push_back(std::move(d));
}
void Renderer::Hider(std::string_view type, const ri::ParamList& params) {
  st_->options.hiderNull = type == "null";
  if (type != "hidden" && type != "null") Warn("Hider \"" + std::string(type) + "\": only \"hidden\" and \"null\" are supported");
  st_->options.jitter = std::clamp(params.GetFloat("jitter", 1), 0.f, 1.f);
  st_->options.occlusionCulling = params.GetFloat("occlusionculling", 1) != 0;
  if (const ri::Param* f = params.Find("depthfilter"); f && !f->strings.empty()) {
    static const std::map<std::string, DepthFilter> kFilters = {{"min", DepthFilter::Min},
                                                                {"max", DepthFilter::Max},
                                                                {"average", DepthFilter::Average},
                                                                {"midpoint", DepthFilter::Midpoint}};
    auto it = kFilters.find(f->strings[0]);
    if (it == kFilters.end()) Warn("Hider \"depthfilter\" \"" + f->strings[0] + "\": unknown (min, max, average, midpoint), ignored");
    else st_->options.depthFilter = it->second;
  }
}

// --- hider: display channels, clipping planes

bool Renderer::ParseDisplayChannels(DisplaySpec& d) {
  if (d.type == "zfile" || d.type == "shadow") {
    if (d.mode != "z") Warn("Display \"" + d.type + "\": writes depth only, mode \"" + d.mode + "\" taken as \"z\"");
    return true;
  }
  auto channels = ParseDisplayMode(d.mode, st_->options.displayChannels);
  if (!channels) {
    Warn("Display \"" + d.name + "\": " + channels.message() + "; display ignored");
    return false;
  }
  d.channels = std::move(*channels);
  return true;
}

void Renderer::DisplayChannel(std::string_view channel, const ri::ParamList& params) {
  auto decl = ParseChannelDecl(std::string(channel));
  if (!decl) return Warn("DisplayChannel: " + decl.message() + ", ignored");
  if (!ParseChannelParams(params, *decl)) return;
  st_->options.displayChannels[decl->name] = *decl;
}

void Renderer::ClippingPlane(float x, float y, float z, float nx, float ny, float nz) {
  // Given in the current space; kept in camera space (before WorldBegin the
  // current transform is camera from that space too).
  const Xform& cameraFromCurrent = st_->transforms.back();
  const DVec3 n = Xform::Normal(cameraFromCurrent.Inverse(), DVec3(nx, ny, nz));
  if (glm::length(n) == 0) return Warn("ClippingPlane: zero normal, ignored");
  st_->options.clipPlanes.push_back({cameraFromCurrent.Point(DVec3(x, y, z)), n});
}

// A display's "string filter" and "float[2] filterwidth" (the frame's
// PixelFilter fills in what is not given); false for an unknown filter.
bool Renderer::ParseDisplayFilter(const ri::ParamList& params, DisplaySpec& d, const char* request) {
  const std::string what = std::string(request) + " \"" + d.name + "\": ";
  const std::string ignored = request == std::string("Display") ? "; display ignored" : "; channel ignored";
  const ri::Param* name = params.Find("filter");
  const ri::Param* width = params.Find("filterwidth");
  if (!(name && !name->strings.empty()) && !(width && width->floats.size() == 2)) return true;
  d.filterSet = true;
  d.filter = st_->options.filter;
  if (name && !name->strings.empty()) {
    d.filter.name = name->strings[0];
    d.filter.func = FindFilter(d.filter.name);
    if (!d.filter.func) {
      Warn(what + "unknown filter \"" + d.filter.name + "\"" + ignored);
      return false;
    }
  }
  if (width && width->floats.size() == 2) {
    const float xw = width->floats[0], yw = width->floats[1];
    if (!(xw > 0) || !(yw > 0) || xw > 64 || yw > 64) {
      Warn(what + "\"filterwidth\" must be in (0, 64]" + ignored);
      return false;
    }
    d.filter.xWidth = xw, d.filter.yWidth = yw;
  }
  return true;
}

AovLayout Renderer::FrameAovs(const std::vector<DisplayTarget>& displays) {
  AovLayout layout;
  for (const DisplayTarget& d : displays)
    for (const OutputChannel& c : d.spec.channels)
      if (c.kind == OutputChannel::Aov && !layout.Add(c.var))
        Warn("Display \"" + d.spec.name + "\": \"" + c.var.name + "\" declared with another type by an earlier display");
  return layout;
}
void Renderer::Option(std::string_view name, const ri::ParamList& params) {
  auto& o = st_->options;
  StoreQueryValues(name, params, o.userOptions);  // for option() in shaders
  if (name == "limits") {
    if (const ri::Param* b = params.Find("bucketsize"); b && b->ints.size() >= 2) {
      // Below 4 pixels a side a bucket computes its filter margin's samples
      // many times over (9 times for 1x1 and a 2-pixel filter) and every
      // primitive is split again in each (a 16x12 frame took seconds).
      o.bucketSize[0] = std::clamp(b->ints[0], 4, 1024), o.bucketSize[1] = std::clamp(b->ints[1], 4, 1024);
      if (o.bucketSize[0] != b->ints[0] || o.bucketSize[1] != b->ints[1]) Warn("Option limits bucketsize: clamped to 4..1024");
    }
    if (const ri::Param* g = params.Find("gridsize"); g && !g->ints.empty()) {
      // Below 16 micropolygons a grid costs far more to set up and shade
      // than its micropolygons (gridsize 1 renders a sphere 7 times slower
      // than 16, and a frame of it for minutes).
      o.gridSize = std::clamp(g->ints[0], 16, 1 << 16);
      if (o.gridSize != g->ints[0]) Warn("Option limits gridsize: clamped to 16..65536");
    }
    if (const ri::Param* e = params.Find("eyesplits"); e && !e->ints.empty()) o.eyeSplits = std::clamp(e->ints[0], 0, 32);
  } else if (name == "searchpath") {
    if (const ri::Param* s = params.Find("shader"); s && !s->strings.empty()) st_->library.SetSearchPath(s->strings[0]);
  } else if (name == "statistics") {
    if (const ri::Param* e = params.Find("endofframe"); e && !e->ints.empty()) endOfFrame_ = std::max(0, e->ints[0]);
  }
  if (name == "searchpath" && !applyingOverrides_) ApplyOptionOverrides(Overrides::SearchPaths);
}

// --- cli: frames and option overrides of the command line ------------------

bool Renderer::FrameSkipped() const { return !config_.frames.Selects(st_->frame, inFrameBlock_); }

void Renderer::ApplyOptionOverrides(Overrides which) {
  applyingOverrides_ = true;
  for (const OptionOverride& o : config_.optionOverrides)
    if ((o.name == "searchpath") == (which == Overrides::SearchPaths)) Option(o.name, o.params);
  applyingOverrides_ = false;
}

void Renderer::Shutter(float open, float close) {
  if (!(close >= open) || !std::isfinite(open) || !std::isfinite(close)) return Warn("Shutter: close before open, ignored");
  st_->options.shutter[0] = open, st_->options.shutter[1] = close;
}

void Renderer::DepthOfField(float fStop, float focalLength, float focalDistance) {
  // RISpec: an infinite fstop is a pinhole camera.
  if (std::isinf(fStop) && fStop > 0) {
    st_->options.fStop = 0;
    return;
  }
  if (!(fStop > 0) || !(focalLength > 0) || !std::isfinite(focalLength) || !(focalDistance > focalLength) ||
      !std::isfinite(focalDistance))
    return Warn("DepthOfField: need fstop > 0, focallength > 0 and a finite focaldistance beyond it, ignored");
  st_->options.fStop = fStop, st_->options.focalLength = focalLength, st_->options.focalDistance = focalDistance;
}

void Renderer::MotionBegin(ri::Floats times) {
  auto& m = st_->motionBlock;
  m = State::MotionBlock{};
  m.open = true;
  m.times.assign(times.begin(), times.end());
  const bool finite = std::all_of(m.times.begin(), m.times.end(), [](float t) { return std::isfinite(t); });
  m.valid = finite && std::is_sorted(m.times.begin(), m.times.end());
  if (!m.valid) Warn("MotionBegin: times must be finite and increase; only the first time is rendered");
  m.base = st_->transforms.back();
}

// The motion of the transform Identity and Transform start from: the
// camera's inside the world.
std::shared_ptr<const MotionKeys> Renderer::BaseMotion() const { return st_->inWorld ? st_->cameraMotion : nullptr; }

bool Renderer::MotionTransform(const Xform& local, bool replace) {
  auto& m = st_->motionBlock;
  if (!m.open) return false;
  const Xform from = replace ? (st_->inWorld ? st_->options.cameraFromWorld : Xform{}) : m.base;
  m.replace = replace;
  m.keys.push_back(local.Then(from));
  return true;
}

void Renderer::MotionEnd() {
  auto& m = st_->motionBlock;
  m.open = false;
  const size_t n = m.times.size();
  const bool usable = m.valid && n >= 1;
  if (!m.keys.empty()) {
    if (m.keys.size() != n) return;  // the front end reported the count
    st_->transforms.back() = m.keys[0];
    auto keys = std::make_shared<MotionKeys>();
    keys->times = m.times;
    const Xform toFirst = m.keys[0].Inverse();
    const std::shared_ptr<const MotionKeys> before = m.replace ? BaseMotion() : st_->motionStack.back();
    for (size_t k = 0; k < n; ++k) {
      Xform moved = toFirst.Then(m.keys[k]);
      // Motion from an earlier block carries on after this one's.
      if (before && before->moved.size() == n) moved = moved.Then(before->moved[k]);
      keys->moved.push_back(moved);
    }
    if (before && before->moved.size() != n)
      Warn("MotionBegin: motion blocks with different numbers of times; the earlier one is dropped");
    st_->motionStack.back() = usable && n > 1 ? keys : nullptr;
    return;
  }
  if (m.prims.empty()) return;
  // Deformation: the block's primitives are the same ones at each time.
  const size_t per = m.prims.size() / n;
  if (!usable || m.prims.size() % n != 0) {
    Warn("MotionBegin: the primitives of a deformation block differ; only the first time is rendered");
    for (size_t j = 0; j < std::max<size_t>(per, 1) && j < m.prims.size(); ++j) NewPrimitives().push_back(std::move(m.prims[j]));
    return;
  }
  for (size_t j = 0; j < per; ++j) {
    std::unique_ptr<Primitive>& first = m.prims[j];
    auto keys = std::make_shared<MotionKeys>();
    keys->times = m.times;
    bool parametric = true;
    for (size_t k = 0; k < n; ++k) parametric &= dynamic_cast<ParametricSurface*>(m.prims[k * per + j].get()) != nullptr;
    for (size_t k = 0; k < n && parametric; ++k) {
      keys->moved.push_back(first->motion && first->motion->moved.size() == n ? first->motion->moved[k] : Xform{});
      // Key 0 is the primitive itself.
      keys->shapes.push_back(k == 0 ? nullptr
                                    : std::shared_ptr<const ParametricSurface>(
                                          static_cast<ParametricSurface*>(m.prims[k * per + j].release())));
    }
    if (!parametric) Warn("MotionBegin: deformation blur of this primitive type is not supported; the first time is rendered");
    else if (n > 1) first->motion = keys;
    NewPrimitives().push_back(std::move(first));
  }
}

// Attributes ----------------------------------------------------------------

void Renderer::Color(ri::Floats c) {
  auto& a = MutableAttributes();
  for (int k = 0; k < 3 && k < int(c.size()); ++k) a.color[k] = c[size_t(k)];
}
void Renderer::Opacity(ri::Floats c) {
  auto& a = MutableAttributes();
  for (int k = 0; k < 3 && k < int(c.size()); ++k) a.opacity[k] = std::clamp(c[size_t(k)], 0.f, 1.f);
}
void Renderer::TextureCoordinates(float s1, float t1, float s2, float t2, float s3, float t3, float s4, float t4) {
  const float tc[8] = {s1, t1, s2, t2, s3, t3, s4, t4};
  std::copy(tc, tc + 8, MutableAttributes().textureCoords);
}

std::shared_ptr<const sl::Program> Renderer::LoadShader(std::string_view name, std::string_view request) {
  auto prog = st_->library.Load(std::string(name));
  if (!prog) {
    Warn(std::string(request) + " \"" + std::string(name) + "\": " + prog.message());
    return nullptr;
  }
  return *prog;
}

bool Renderer::BindShader(std::string_view name, std::string_view request, const ri::ParamList& params,
                          ShaderBinding& out) {
  out.program = LoadShader(name, request);
  if (!out.program) return false;
  out.cameraFromShader = st_->transforms.back();
  const Xform shaderFromCamera = out.cameraFromShader.Inverse();
  const sl::Program& p = *out.program;
  for (const ri::Param& rp : params) {
    const int r = p.FindReg(rp.name, sl::RegKind::Param);
    if (r < 0) {
      Warn(std::string(request) + " \"" + std::string(name) + "\": the shader has no parameter \"" + rp.name + "\"");
      continue;
    }
    const sl::Reg& reg = p.regs[size_t(r)];
    BoundParam bp;
    bp.name = rp.name;
    if (reg.type == sl::BaseType::String) {
      if (rp.strings.empty()) {
        Warn(std::string(request) + ": parameter \"" + rp.name + "\" of \"" + std::string(name) + "\" needs a string");
        continue;
      }
      bp.strings = {rp.strings[0]};
    } else {
      bp.floats = rp.floats;
      if (bp.floats.empty())
        for (int i : rp.ints) bp.floats.push_back(float(i));
      const int comps = ValuesPerElement(reg.type);
      if (bp.floats.empty() || bp.floats.size() % size_t(comps) != 0) {
        Warn(std::string(request) + ": parameter \"" + rp.name + "\" of \"" + std::string(name) + "\" has the wrong number of values");
        continue;
      }
      bp.count = int(bp.floats.size() / size_t(comps));
      // RIB points, vectors and normals are in the current space: the shader wants camera space.
      for (size_t i = 0; comps == 3 && i + 2 < bp.floats.size(); i += 3) {
        const DVec3 v(bp.floats[i], bp.floats[i + 1], bp.floats[i + 2]);
        DVec3 c = v;
        if (reg.type == sl::BaseType::Point) c = out.cameraFromShader.Point(v);
        if (reg.type == sl::BaseType::Vector) c = out.cameraFromShader.Vector(v);
        if (reg.type == sl::BaseType::Normal) c = Xform::Normal(shaderFromCamera, v);
        bp.floats[i] = float(c.x), bp.floats[i + 1] = float(c.y), bp.floats[i + 2] = float(c.z);
      }
    }
    out.params.push_back(std::move(bp));
  }
  return true;
}

void Renderer::LightSource(std::string_view name, const ri::Handle& handle, const ri::ParamList& params) {
  AddLight(name, handle, params, false);
}

void Renderer::AddLight(std::string_view name, const ri::Handle& handle, const ri::ParamList& params, bool area) {
  const char* request = area ? "AreaLightSource" : "LightSource";
  Light light;
  light.handle = handle.name;
  light.area = area;
  if (!BindShader(name, request, params, light.shader)) return;
  if (light.shader.program->shaderType != "light") {
    Warn(std::string(request) + " \"" + std::string(name) + "\": is a " + light.shader.program->shaderType +
         " shader, not a light");
    return;
  }
  const int index = int(st_->shading.lights.size());
  st_->shading.lights.push_back(std::move(light));
  st_->lightHandles[handle.name] = index;
  auto& a = MutableAttributes();
  a.lights.push_back(index);
  if (area) a.areaLight = index;  // the geometry that follows is the light's
}

void Renderer::Illuminate(const ri::Handle& handle, int onOff) {
  auto it = st_->lightHandles.find(handle.name);
  if (it == st_->lightHandles.end()) return Warn("Illuminate: no light \"" + handle.name + "\"");
  auto& lights = MutableAttributes().lights;
  lights.erase(std::remove(lights.begin(), lights.end(), it->second), lights.end());
  if (onOff) lights.push_back(it->second);
}

void Renderer::Surface(std::string_view name, const ri::ParamList& params) {
  MutableAttributes().surfaceGroup.reset();
  auto binding = std::make_shared<ShaderBinding>();
  if (!BindShader(name, "Surface", params, *binding)) {
    MutableAttributes().surface.reset();  // RISpec: the default surface
    return;
  }
  if (binding->program->shaderType != "surface") {
    Warn("Surface \"" + std::string(name) + "\": is a " + binding->program->shaderType + " shader, not a surface");
    MutableAttributes().surface.reset();
    return;
  }
  MutableAttributes().surface = std::move(binding);
}

void Renderer::ShadingRate(float size) {
  float rate = size;
  const float floor = std::max(0.01f, config_.minShadingRate);
  if (!(rate >= floor)) {
    Warn("ShadingRate " + std::to_string(size) + ": below " + std::to_string(floor) + ", clamped to it");
    rate = floor;
  }
  MutableAttributes().shadingRate = rate;
}
void Renderer::ShadingInterpolation(std::string_view type) { MutableAttributes().smoothShading = type == "smooth"; }
void Renderer::Matte(int onOff) { MutableAttributes().matte = onOff != 0; }
void Renderer::Orientation(std::string_view o) {
  // RISpec: "lh" and "rh" name the handedness itself; "outside" and "inside"
  // the same as, or the opposite of, the current transformation's.
  auto& a = MutableAttributes();
  a.absoluteOrientation = o == "lh" || o == "rh";
  a.reverseOrientation = o == "inside" || o == "rh";
}
void Renderer::ReverseOrientation() {
  auto& a = MutableAttributes();
  a.reverseOrientation = !a.reverseOrientation;
}
void Renderer::Sides(int sides) { MutableAttributes().sides = sides == 1 ? 1 : 2; }

// --- shade: Displacement, Atmosphere, Interior/Exterior, AreaLightSource, Imager, Attribute

std::shared_ptr<const ShaderBinding> Renderer::BindOfType(std::string_view name, std::string_view request,
                                                          const ri::ParamList& params, const char* type) {
  auto binding = std::make_shared<ShaderBinding>();
  if (!BindShader(name, request, params, *binding)) return nullptr;
  if (binding->program->shaderType != type) {
    Warn(std::string(request) + " \"" + std::string(name) + "\": is a " + binding->program->shaderType +
         " shader, not a " + type + " shader");
    return nullptr;
  }
  return binding;
}

void Renderer::Displacement(std::string_view name, const ri::ParamList& params) {
  MutableAttributes().displacement = BindOfType(name, "Displacement", params, "displacement");
}
void Renderer::Atmosphere(std::string_view name, const ri::ParamList& params) {
  MutableAttributes().atmosphere = BindOfType(name, "Atmosphere", params, "volume");
}
void Renderer::Interior(std::string_view name, const ri::ParamList& params) {
  MutableAttributes().interior = BindOfType(name, "Interior", params, "volume");
  Warn("Interior: volume shaders inside objects are stored but not applied (no ray tracing of volumes)");
}
void Renderer::Exterior(std::string_view name, const ri::ParamList& params) {
  MutableAttributes().exterior = BindOfType(name, "Exterior", params, "volume");
  Warn("Exterior: volume shaders along reflected rays are stored but not applied (no ray tracing of volumes)");
}
void Renderer::AreaLightSource(std::string_view name, const ri::Handle& handle, const ri::ParamList& params) {
  AddLight(name, handle, params, true);
}
void Renderer::Imager(std::string_view name, const ri::ParamList& params) {
  if (name.empty() || name == "null") {
    st_->options.imager.reset();
    return;
  }
  st_->options.imager = BindOfType(name, "Imager", params, "imager");
}

void Renderer::Attribute(std::string_view name, const ri::ParamList& params) {
  auto& a = MutableAttributes();
  StoreQueryValues(name, params, a.userAttributes);  // attribute("user:foo") and the like
  if (name == "cull") return CullAttribute(params);
  if (name == "trace") {
    if (const ri::Param* b = params.Find("bias"); b && !b->floats.empty() && std::isfinite(b->floats[0]))
      a.traceBias = std::max(0.f, b->floats[0]);
    return;
  }
  if (name != "displacementbound") return;
  if (const ri::Param* r = params.Find("sphere"); r && !r->floats.empty()) a.displacementBound = std::max(0.f, r->floats[0]);
  const std::string space = params.GetString("coordinatesystem", "object");
  a.boundSpace = space;
  a.boundInObject = space == "object";
  if (space == "object" || space == "shader" || space == "current") {
    // "shader" and "current": the space in effect now, kept as it is now.
    a.cameraFromBoundSpace = st_->transforms.back();
  } else if (space == "camera") {
    a.cameraFromBoundSpace = Xform{};
  } else if (auto it = st_->shading.spaces.find(space); it != st_->shading.spaces.end()) {
    a.cameraFromBoundSpace = it->second;
  } else {
    Warn("Attribute \"displacementbound\": no coordinate system \"" + space + "\", using object space");
    a.boundInObject = true;
    a.boundSpace = "object";
  }
}

// Transformations -------------------------------------------------------------

void Renderer::Identity() {
  if (MotionTransform(Xform{}, true)) return;
  st_->transforms.back() = st_->inWorld ? st_->options.cameraFromWorld : Xform{};
  st_->motionStack.back() = BaseMotion();
}
void Renderer::Transform(const ri::Matrix& m) {
  if (MotionTransform(Xform::FromRi(m), true)) return;
  st_->transforms.back() = Xform::FromRi(m).Then(st_->inWorld ? st_->options.cameraFromWorld : Xform{});
  st_->motionStack.back() = BaseMotion();
}
void Renderer::ConcatTransform(const ri::Matrix& m) {
  if (MotionTransform(Xform::FromRi(m), false)) return;
  st_->transforms.back() = Xform::FromRi(m).Then(st_->transforms.back());
}
void Renderer::Perspective(float fov) { CameraPerspective(fov); }
void Renderer::Translate(float x, float y, float z) {
  if (MotionTransform(Xform::Translate(x, y, z), false)) return;
  st_->transforms.back() = Xform::Translate(x, y, z).Then(st_->transforms.back());
}
void Renderer::Rotate(float angle, float x, float y, float z) {
  if (MotionTransform(Xform::Rotate(angle, DVec3(x, y, z)), false)) return;
  st_->transforms.back() = Xform::Rotate(angle, DVec3(x, y, z)).Then(st_->transforms.back());
}
void Renderer::Scale(float x, float y, float z) {
  if (MotionTransform(Xform::Scale(x, y, z), false)) return;
  st_->transforms.back() = Xform::Scale(x, y, z).Then(st_->transforms.back());
}
void Renderer::CoordinateSystem(std::string_view space) { st_->shading.spaces[std::string(space)] = st_->transforms.back(); }
void Renderer::CoordSysTransform(std::string_view space) {
  auto it = st_->shading.spaces.find(std::string(space));
  if (it == st_->shading.spaces.end()) return Warn("CoordSysTransform: no coordinate system \"" + std::string(space) + "\"");
  st_->transforms.back() = it->second;
  st_->motionStack.back() = BaseMotion();
}

// Primitives ----------------------------------------------------------------

void Renderer::AddPrimitive(std::unique_ptr<Primitive> p) {
  if (!st_->inWorld) return Warn("geometry outside WorldBegin/WorldEnd ignored");
  if (FrameSkipped()) return;  // --frames leaves this frame out: nothing to keep
  if (!DetailVisible()) return;  // --- sweep: another DetailRange's representation is drawn
  p->attributes = SharedAttributes();
  p->cameraFromObject = st_->transforms.back();
  p->motion = st_->motionStack.back();
  p->rayInstance = rayInstance_;  // --- visinst
  if (st_->motionBlock.open) return st_->motionBlock.prims.push_back(std::move(p));  // keys of a deformation
  NewPrimitives().push_back(std::move(p));
}

// --- visinst
std::shared_ptr<const RayInstance> Renderer::NewRayInstance(std::shared_ptr<const void> object) const {
  return std::make_shared<const RayInstance>(RayInstance{std::move(object), st_->transforms.back()});
}

void Renderer::AddQuadric(QuadricKind kind, std::initializer_list<double> args, float thetaMaxDegrees,
                          const ri::ParamList& params) {
  Quadric q;
  q.kind = kind;
  const std::vector<double> a(args);
  if (kind == QuadricKind::Hyperboloid) {
    q.p1 = DVec3(a[0], a[1], a[2]), q.p2 = DVec3(a[3], a[4], a[5]);
  } else {
    double* fields[] = {&q.a, &q.b, &q.c, &q.d};
    for (size_t i = 0; i < a.size() && i < 4; ++i) *fields[i] = a[i];
  }
  q.thetaMax = double(thetaMaxDegrees) * kPi / 180;
  const int corners[4] = {0, 1, 2, 3};
  q.vars = std::make_shared<const std::vector<PrimVar>>(PrimVarsFromParams(params, corners, 0, corners));
  AddPrimitive(std::make_unique<Quadric>(q));
}

void Renderer::Sphere(float radius, float zMin, float zMax, float thetaMax, const ri::ParamList& params) {
  if (radius == 0 || thetaMax == 0) return;
  const float r = std::abs(radius);
  AddQuadric(QuadricKind::Sphere, {radius, std::clamp(std::min(zMin, zMax), -r, r), std::clamp(std::max(zMin, zMax), -r, r)},
             thetaMax, params);
}
void Renderer::Cone(float height, float radius, float thetaMax, const ri::ParamList& params) {
  AddQuadric(QuadricKind::Cone, {height, radius}, thetaMax, params);
}
void Renderer::Cylinder(float radius, float zMin, float zMax, float thetaMax, const ri::ParamList& params) {
  AddQuadric(QuadricKind::Cylinder, {radius, zMin, zMax}, thetaMax, params);
}
void Renderer::Hyperboloid(float x1, float y1, float z1, float x2, float y2, float z2, float thetaMax,
                           const ri::ParamList& params) {
  AddQuadric(QuadricKind::Hyperboloid, {x1, y1, z1, x2, y2, z2}, thetaMax, params);
}
void Renderer::Paraboloid(float rMax, float zMin, float zMax, float thetaMax, const ri::ParamList& params) {
  AddQuadric(QuadricKind::Paraboloid, {rMax, zMin, zMax}, thetaMax, params);
}
void Renderer::Disk(float height, float radius, float thetaMax, const ri::ParamList& params) {
  AddQuadric(QuadricKind::Disk, {height, radius}, thetaMax, params);
}
void Renderer::Torus(float majorRadius, float minorRadius, float phiMin, float phiMax, float thetaMax,
                     const ri::ParamList& params) {
  AddQuadric(QuadricKind::Torus, {majorRadius, minorRadius, double(phiMin) * kPi / 180, double(phiMax) * kPi / 180},
             thetaMax, params);
}

void Renderer::Polygon(const ri::ParamList& params) {
  const ri::Param* P = params.Find("P");
  if (!P) return Warn("Polygon: no \"P\", skipped");
  const int n = int(P->floats.size() / 3);
  std::vector<int> verts(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) verts[size_t(i)] = i;
  const int counts[1] = {n}, loops[1] = {1};
  AddPolygonPatches("Polygon", ri::Ints(loops, 1), ri::Ints(counts, 1), verts, params);
}

void Renderer::PointsPolygons(ri::Ints nVertices, ri::Ints vertices, const ri::ParamList& params) {
  const std::vector<int> ones(nVertices.size(), 1);
  AddPolygonPatches("PointsPolygons", ones, nVertices, vertices, params);
}

// --- geom: general polygons, Basis, bicubic patches, NuPatch

void Renderer::AddPolygonPatches(const char* request, ri::Ints nLoops, ri::Ints nVertices, ri::Ints vertices,
                                 const ri::ParamList& params) {
  if (!params.Find("P")) return Warn(std::string(request) + ": no \"P\", skipped");
  auto mesh = std::make_shared<PolygonMeshData>();
  const int skipped = PolygonFacePatches(params, nLoops, nVertices, vertices, mesh->patches);
  if (skipped)
    Warn(std::string(request) + ": " + std::to_string(skipped) +
         " face(s) skipped (fewer than 3 vertices, bad counts or indices, no area, or points not finite)");
  // --- mesh: a mesh of several patches is one primitive (polygonmesh.h),
  // except where each face must be a primitive of its own: the keys of a
  // deformation block (matched primitive by primitive) and the geometry of
  // an area light.
  if (mesh->patches.size() >= 2 && !st_->motionBlock.open && SharedAttributes()->areaLight < 0) {
    SortPatchesSpatially(params, vertices, mesh->patches);  // --- shpass4: compact halves (patchorder.h)
    mesh->params = params;
    mesh->vertices.assign(vertices.begin(), vertices.end());
    mesh->hiderNull = st_->options.hiderNull;  // --- rendersh: vertices shaded once (meshvertices.h)
    if (mesh->hiderNull)  // --- relight: light loops too, when the lights are pointwise
      mesh->lightsPointwise = LightsShadePointwise(st_->shading.lights, SharedAttributes()->lights);
    auto prim = std::make_unique<PolygonMesh>();
    prim->hi = int(mesh->patches.size());
    prim->mesh = std::move(mesh);
    return AddPrimitive(std::move(prim));
  }
  for (const FacePatch& fp : mesh->patches) AddPrimitive(MakeFacePatch(params, vertices, fp));
}

void Renderer::GeneralPolygon(ri::Ints nVertices, const ri::ParamList& params) {
  const ri::Param* P = params.Find("P");
  if (!P) return Warn("GeneralPolygon: no \"P\", skipped");
  std::vector<int> verts(P->floats.size() / 3);
  for (size_t i = 0; i < verts.size(); ++i) verts[i] = int(i);
  const int loops[1] = {int(nVertices.size())};
  AddPolygonPatches("GeneralPolygon", ri::Ints(loops, 1), nVertices, verts, params);
}

void Renderer::PointsGeneralPolygons(ri::Ints nLoops, ri::Ints nVertices, ri::Ints vertices,
                                     const ri::ParamList& params) {
  AddPolygonPatches("PointsGeneralPolygons", nLoops, nVertices, vertices, params);
}

void Renderer::Basis(const ri::Basis& uBasis, int uStep, const ri::Basis& vBasis, int vStep) {
  auto& a = MutableAttributes();
  a.uBasis = uBasis.matrix, a.vBasis = vBasis.matrix;
  a.uStep = uStep, a.vStep = vStep;
  if (uStep < 1 || vStep < 1) Warn("Basis: steps must be at least 1; patches with this basis will be skipped");
}

void Renderer::Patch(std::string_view type, const ri::ParamList& params) {
  const int n = type == "bicubic" ? 4 : 2;
  PatchMeshResult r = MakePatchMesh(type, n, "nonperiodic", n, "nonperiodic", params, *SharedAttributes());
  if (!r.error.empty()) return Warn("Patch \"" + std::string(type) + "\": " + r.error + ", skipped");
  for (auto& p : r.patches) AddPrimitive(std::move(p));
}

void Renderer::PatchMesh(std::string_view type, int nu, std::string_view uWrap, int nv, std::string_view vWrap,
                         const ri::ParamList& params) {
  PatchMeshResult r = MakePatchMesh(type, nu, uWrap, nv, vWrap, params, *SharedAttributes());
  if (!r.error.empty()) return Warn("PatchMesh \"" + std::string(type) + "\": " + r.error + ", skipped");
  for (auto& p : r.patches) AddPrimitive(std::move(p));
}

void Renderer::NuPatch(int nu, int uOrder, ri::Floats uKnot, float uMin, float uMax, int nv, int vOrder,
                       ri::Floats vKnot, float vMin, float vMax, const ri::ParamList& params) {
  PatchMeshResult r =
      MakeNuPatch(nu, uOrder, uKnot, uMin, uMax, nv, vOrder, vKnot, vMin, vMax, params, SharedAttributes()->trimLoops);
  if (!r.error.empty()) return Warn("NuPatch: " + r.error + ", skipped");
  for (auto& p : r.patches) AddPrimitive(std::move(p));
}

void Renderer::TrimCurve(ri::Ints nCurves, ri::Ints order, ri::Floats knot, ri::Floats min, ri::Floats max, ri::Ints n,
                         ri::Floats u, ri::Floats v, ri::Floats w) {
  std::string error;
  auto loops = MakeTrimLoops(nCurves, order, knot, min, max, n, u, v, w, &error);
  if (!loops) return Warn("TrimCurve: " + error + ", ignored");
  MutableAttributes().trimLoops = std::move(loops);
}

// --- end geom

// --- subdiv: SubdivisionMesh, Points, Curves ---------------------------------

void Renderer::SubdivisionMesh(std::string_view scheme, ri::Ints nVertices, ri::Ints vertices, ri::Strings tags,
                               ri::Ints nArgs, ri::Ints intArgs, ri::Floats floatArgs, const ri::ParamList& params) {
  std::vector<std::unique_ptr<ParametricSurface>> faces;
  std::vector<std::string> warnings;
  SubdivisionFaces(scheme, nVertices, vertices, tags, nArgs, intArgs, floatArgs, params, faces, warnings);
  AddSurfaces(faces, warnings);
}

void Renderer::AddSurfaces(std::vector<std::unique_ptr<ParametricSurface>>& surfaces,
                           const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) Warn(w);
  for (auto& s : surfaces) AddPrimitive(std::move(s));
}

void Renderer::Points(const ri::ParamList& params) {
  std::vector<std::unique_ptr<ParametricSurface>> discs;
  std::vector<std::string> warnings;
  PointDiscs(params, st_->transforms.back(), st_->options.perspective, discs, warnings);
  AddSurfaces(discs, warnings);
}

void Renderer::Curves(std::string_view type, ri::Ints nVertices, std::string_view wrap, const ri::ParamList& params) {
  std::vector<std::unique_ptr<ParametricSurface>> ribbons;
  std::vector<std::string> warnings;
  const Attributes& a = st_->attributes.back();
  CurveRibbons(type, nVertices, wrap, params, a.vBasis.data(), a.vStep, st_->transforms.back(), st_->options.perspective,
               ribbons, warnings);
  AddSurfaces(ribbons, warnings);
}

// --- compat: the raster area a procedural's bound covers (RunProgram's
// "detail"): its camera-space box projected, clamped to the image; the
// whole image when the box reaches behind the eye.
double Renderer::RasterArea(const ri::Bound& b) {
  const reyes::Camera camera(st_->options);
  const auto r = BoundRasterRect(st_->options, st_->transforms.back(), b);
  if (!r) return double(camera.xRes) * camera.yRes;
  const double w = std::clamp(r->x1, 0.0, double(camera.xRes)) - std::clamp(r->x0, 0.0, double(camera.xRes));
  const double h = std::clamp(r->y1, 0.0, double(camera.yRes)) - std::clamp(r->y0, 0.0, double(camera.yRes));
  return w * h;
}

// --- features: Perspective as the camera's projection, Attribute "cull" --------

// RISpec's Perspective concatenates a projective transform. Before
// WorldBegin, as the first camera transform under an orthographic
// projection (the default, or Projection "orthographic"), it is the same
// camera as Projection "perspective" "fov" with that fov (its x/z, y/z
// then go through the screen window), which is how it is taken: camera
// space stays the eye's space the shaders light in. Anywhere else (after
// other camera transforms, under a perspective projection, in the world,
// where it would make the object space projective) one warning, ignored.
void Renderer::CameraPerspective(float fov) {
  auto& o = st_->options;
  const char* why = nullptr;
  if (st_->inWorld) why = "inside the world (a projective object transform)";
  else if (st_->motionBlock.open) why = "inside a motion block";
  else if (o.perspective) why = "after Projection \"perspective\"";
  else if (st_->transforms.back().m != Xform{}.m) why = "after other camera transforms (only as the first one)";
  if (why) return Warn(std::string("Perspective: not supported ") + why + ", ignored");
  if (!(fov > 0 && fov < 180)) return Warn("Perspective: fov " + NumberText(fov) + " is not between 0 and 180, ignored");
  o.perspective = true;
  o.fov = fov;
}

// Attribute "cull" "int hidden" [0|1] and "int backfacing" [0|1] (PRMan):
// 0 shades what would be culled (hidden or wholly backfacing one-sided
// grids) without making it visible.
void Renderer::CullAttribute(const ri::ParamList& params) {
  auto& a = MutableAttributes();
  for (const ri::Param& p : params) {
    const bool number = !p.ints.empty() || !p.floats.empty();
    const bool on = !p.ints.empty() ? p.ints[0] != 0 : (!p.floats.empty() && p.floats[0] != 0);
    if (!number) Warn("Attribute \"cull\" \"" + p.name + "\": needs a number, ignored");
    else if (p.name == "hidden") a.cullHidden = on;
    else if (p.name == "backfacing") a.cullBackfacing = on;
    else Warn("Attribute \"cull\" \"" + p.name + "\": unknown (hidden, backfacing), ignored");
  }
}

// Blobby: the field's triangles (blobby.h) as PointsPolygons. The lattice
// has one cell per 8 micropolygon sides of the field's bound on screen,
// 32..128 cells along its longest side (64 when the bound reaches behind
// the eye): at least 16 cells across a lone blob, whose triangles then
// stay within 0.3% of its radius, and on screen well below a pixel, while
// the dicing makes the micropolygons.
void Renderer::Blobby(int nLeaf, ri::Ints code, ri::Floats floats, ri::Strings strings, const ri::ParamList& params) {
  if (!st_->inWorld) return Warn("geometry outside WorldBegin/WorldEnd ignored");
  if (FrameSkipped()) return;
  BlobbyField field;
  std::string error;
  std::vector<std::string> warnings;
  if (!field.Parse(nLeaf, code, floats, strings, &error, warnings)) return Warn("Blobby: " + error + ", skipped");
  int cells = 64;
  if (const Box& b = field.Bound(); !b.Empty()) {
    const reyes::Camera camera(st_->options);
    const Xform& m = st_->transforms.back();
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    bool behind = false;
    for (int k = 0; k < 8 && !behind; ++k) {
      const DVec3 c = m.Point(DVec3((k & 1) ? b.hi.x : b.lo.x, (k & 2) ? b.hi.y : b.lo.y, (k & 4) ? b.hi.z : b.lo.z));
      if (camera.perspective && c.z <= 0) behind = true;
      const DVec3 r = camera.ToRaster(c);
      x0 = std::min(x0, r.x), x1 = std::max(x1, r.x), y0 = std::min(y0, r.y), y1 = std::max(y1, r.y);
    }
    const double side = std::min(std::max(x1 - x0, y1 - y0), 4.0 * std::max(camera.xRes, camera.yRes));
    const double micro = 8 * std::sqrt(std::max(st_->attributes.back().shadingRate, 0.01f));
    if (!behind && std::isfinite(side)) cells = int(std::clamp(std::ceil(side / micro), 32.0, 128.0));
  }
  // Every lattice point evaluates every leaf: at most about 2^27 leaf
  // evaluations (a Blobby of a million leaves gets a coarse lattice, not an hour).
  cells = std::max(8, std::min(cells, int(std::cbrt(double(1 << 27) / std::max(1, field.Leaves())))));
  BlobbyMesh mesh = PolygoniseBlobby(field, cells, params, warnings);
  for (const std::string& w : warnings) Warn("Blobby: " + w);
  if (mesh.nVertices.empty()) return;
  PointsPolygons(mesh.nVertices, mesh.vertices, mesh.params);
}

// DisplayChannel "quantize" [zero one min max], "dither" d, "string filter"
// and "float[2] filterwidth": the channel's own, over its display's. False
// (with a warning, the channel ignored) for values that cannot be used.
bool Renderer::ParseChannelParams(const ri::ParamList& params, ChannelDecl& d) {
  const std::string what = "DisplayChannel \"" + d.name + "\": ";
  if (const ri::Param* q = params.Find("quantize")) {
    if (q->ints.size() != 4 && q->floats.size() != 4) return Warn(what + "\"quantize\" takes 4 values; ignored"), false;
    auto at = [&](int i) { return q->ints.size() == 4 ? float(q->ints[size_t(i)]) : q->floats[size_t(i)]; };
    if (at(2) > at(3)) return Warn(what + "\"quantize\" min is above max; ignored"), false;
    d.quantizeSet = true;
    d.quantize = reyes::Quantize{at(1), at(2), at(3), 0.5f, at(0)};
  }
  if (const ri::Param* q = params.Find("dither"); q && (!q->floats.empty() || !q->ints.empty())) {
    d.ditherSet = true;
    d.dither = !q->floats.empty() ? q->floats[0] : float(q->ints[0]);
    d.quantize.dither = d.dither;
  }
  DisplaySpec spec;  // the display filter's parser, on the channel's parameters
  spec.name = d.name;
  if (!ParseDisplayFilter(params, spec, "DisplayChannel")) return false;
  d.filterSet = spec.filterSet;
  d.filter = spec.filter;
  return true;
}

// --- lazyproc: the state procedural.cpp swaps and reads --------------------

void Renderer::SwapExpansionState(ExpansionState& s) {
  std::swap(st_->attributes, s.attributes);
  std::swap(st_->transforms, s.transforms);
  std::swap(st_->motionStack, s.motion);
  std::swap(st_->shared, s.shared);
}
std::vector<std::unique_ptr<Primitive>>& Renderer::FramePrimitives() { return st_->prims; }
std::vector<std::unique_ptr<Primitive>>& Renderer::NewPrimitives() { return expansionSink_ ? *expansionSink_ : st_->prims; }
const FrameShading& Renderer::CurrentShading() const { return st_->shading; }
const Options& Renderer::CurrentOptions() const { return st_->options; }
bool Renderer::InMotionBlock() const { return st_->motionBlock.open; }

// --- sweep: level of detail (levelofdetail.h). Detail measures its bound
// in the current space when it is given; the range and the measure are
// attributes of the primitives that follow.
void Renderer::Detail(const ri::Bound& bound) {
  for (float v : bound)
    if (!std::isfinite(v)) return Warn("Detail: the bound is not finite, ignored");
  MutableAttributes().detail =
      DetailArea(st_->options, st_->transforms.back(), bound) * double(st_->options.relativeDetail);
}

void Renderer::DetailRange(float minVisible, float lowerTransition, float upperTransition, float maxVisible) {
  if (!(minVisible <= lowerTransition && lowerTransition <= upperTransition && upperTransition <= maxVisible))
    return Warn("DetailRange: the values must not decrease, ignored");
  float* r = MutableAttributes().detailRange;
  r[0] = minVisible, r[1] = lowerTransition, r[2] = upperTransition, r[3] = maxVisible;
}

void Renderer::RelativeDetail(float relativeDetail) {
  if (!(relativeDetail >= 0) || !std::isfinite(relativeDetail)) return Warn("RelativeDetail: must be 0 or more, ignored");
  st_->options.relativeDetail = relativeDetail;
}

bool Renderer::DetailVisible() const {
  const Attributes& a = st_->attributes.back();
  return a.detail < 0 || DetailRangeVisible(a.detail, a.detailRange);
}

}  // namespace shl::reyes
