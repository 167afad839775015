#include "tools/shpass/passfile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <set>

#include <toml++/toml.h>

#include "tools/shpass/envlight.h"

namespace shl::shpass {
namespace {

namespace fs = std::filesystem;

struct Kind {
  PassKind kind;
  const char* name;
  const char* defaultInput;  // the kind of pass it reads, "" for none
  int defaultSamples;
};
constexpr Kind kKinds[] = {
    {PassKind::RenderSH, "RenderSH", "", 16},  // shBake.sl's Samples: 16 x 16 = 256 rays
    {PassKind::BakeSHLighting, "BakeSHLighting", "RenderSH", 0},
    {PassKind::MakeSH, "MakeSH", "BakeSHLighting", 0},
    {PassKind::Final, "final", "MakeSH", 0},
    {PassKind::AO, "AO", "", 256},
    {PassKind::ShadowMap, "ShadowMap", "", 16},
    {PassKind::PointAO, "PointAO", "", 256},
    {PassKind::AreaLight, "AreaLight", "", 16},
};

const Kind* FindKind(const std::string& name) {
  for (const Kind& k : kKinds)
    if (name == k.name) return &k;
  return nullptr;
}
const Kind& KindOf(PassKind kind) {
  for (const Kind& k : kKinds)
    if (k.kind == kind) return k;
  return kKinds[0];
}

// Thrown inside the parser with the node the problem is at.
struct Problem {
  toml::source_region where;
  std::string what;
};

// Reads one table: every key it is asked for is marked, so the keys left
// over at Finish are unknown (a typo is an error, not a silent default).
class TableReader {
 public:
  TableReader(const toml::table& t, std::string context) : t_(t), context_(std::move(context)) {}

  const toml::node* Get(const std::string& key) {
    seen_.insert(key);
    return t_.get(key);
  }
  std::string String(const std::string& key, std::string fallback) {
    const toml::node* n = Get(key);
    if (!n) return fallback;
    if (!n->is_string()) throw Problem{n->source(), context_ + key + ": expected a string"};
    return std::string(*n->value<std::string>());
  }
  double Number(const std::string& key, double fallback, double lo, double hi) {
    const toml::node* n = Get(key);
    if (!n) return fallback;
    const std::optional<double> v = n->value<double>();
    if (!v || !(n->is_integer() || n->is_floating_point()))
      throw Problem{n->source(), context_ + key + ": expected a number"};
    if (!std::isfinite(*v) || *v < lo || *v > hi)
      throw Problem{n->source(), context_ + key + ": " + FormatValue(*v) + " is outside " + FormatValue(lo) + ".." +
                                     FormatValue(hi)};
    return *v;
  }
  int Integer(const std::string& key, int fallback, int lo, int hi) {
    const toml::node* n = Get(key);
    if (n && !n->is_integer()) throw Problem{n->source(), context_ + key + ": expected an integer"};
    return int(Number(key, fallback, lo, hi));
  }
  // [x, y, z] of numbers (count of them).
  std::vector<double> Numbers(const std::string& key, size_t count) {
    const toml::node* n = Get(key);
    if (!n) return {};
    const toml::array* a = n->as_array();
    std::vector<double> out;
    if (a)
      for (const toml::node& e : *a)
        if (auto v = e.value<double>(); v && std::isfinite(*v) && (e.is_integer() || e.is_floating_point()))
          out.push_back(*v);
    if (!a || a->size() != count || out.size() != count)
      throw Problem{n->source(), context_ + key + ": expected an array of " + std::to_string(count) + " numbers"};
    return out;
  }
  bool Bool(const std::string& key, bool fallback) {
    const toml::node* n = Get(key);
    if (!n) return fallback;
    if (!n->is_boolean()) throw Problem{n->source(), context_ + key + ": expected true or false"};
    return *n->value<bool>();
  }
  // A string that must be one of `choices` (listed in the message).
  std::string Choice(const std::string& key, const std::string& fallback, std::initializer_list<const char*> choices) {
    const std::string v = String(key, fallback);
    std::string list;
    for (const char* c : choices) {
      if (v == c) return v;
      list += std::string(list.empty() ? "" : ", ") + c;
    }
    throw Problem{t_.get(key)->source(), context_ + key + ": '" + v + "' is not one of " + list};
  }
  Vec3 Vector(const std::string& key, Vec3 fallback) {
    const std::vector<double> v = Numbers(key, 3);
    return v.empty() ? fallback : Vec3(float(v[0]), float(v[1]), float(v[2]));
  }
  // A string or an array of strings.
  std::vector<std::string> Strings(const std::string& key) {
    const toml::node* n = Get(key);
    if (!n) return {};
    if (n->is_string()) return {std::string(*n->value<std::string>())};
    std::vector<std::string> out;
    const toml::array* a = n->as_array();
    if (a)
      for (const toml::node& e : *a)
        if (e.is_string()) out.push_back(std::string(*e.value<std::string>()));
    if (!a || out.size() != a->size()) throw Problem{n->source(), context_ + key + ": expected a string or an array of strings"};
    return out;
  }
  void Finish() const {
    for (const auto& [key, node] : t_)
      if (!seen_.count(std::string(key.str())))
        throw Problem{key.source(), "unknown key '" + context_ + std::string(key.str()) + "'"};
  }

 private:
  static std::string FormatValue(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }
  const toml::table& t_;
  std::string context_;
  std::set<std::string> seen_;
};

const toml::table& TableAt(const toml::node* n, const std::string& what) {
  if (!n->is_table()) throw Problem{n->source(), what + ": expected a table"};
  return *n->as_table();
}

std::string Resolve(const std::string& baseDir, const std::string& path);

// trace_sun = true | false | "auto" (the default: the map decides).
Light::SunTrace ReadSunTrace(TableReader& r) {
  const toml::node* n = r.Get("trace_sun");
  if (!n) return Light::SunTrace::Auto;
  if (n->is_boolean()) return *n->value<bool>() ? Light::SunTrace::On : Light::SunTrace::Off;
  if (n->is_string() && *n->value<std::string>() == "auto") return Light::SunTrace::Auto;
  throw Problem{n->source(), "light.trace_sun: expected true, false or \"auto\""};
}

// The keys of an SH light source (type latlong or sh).
void ReadEnvironmentLight(const toml::table& t, TableReader& r, const std::string& baseDir, Light& l) {
  const toml::node* mapNode = r.Get("map");
  if (!mapNode) throw Problem{t.source(), "light '" + l.name + "': a " + std::string(l.source == Light::Source::LatLong ? "latlong" : "sh") +
                                          " light needs map = \"FILE\""};
  l.map = Resolve(baseDir, r.String("map", ""));
  std::error_code ec;
  if (!fs::is_regular_file(l.map, ec)) throw Problem{mapNode->source(), "light '" + l.name + "': map " + l.map + ": no such file"};
  l.rotation = float(r.Number("rotation", 0, -1e6, 1e6));
  l.mapUp = r.Choice("up", l.mapUp, {"z", "y"});
  l.window = r.Choice("window", l.window, {"none", "hanning", "lanczos"});
  if (l.source == Light::Source::LatLong) {
    l.layout = r.Choice("layout", l.layout, {"thesis", "blender"});
    l.traceSun = ReadSunTrace(r);
    l.sunCone = float(r.Number("sun_cone", l.sunCone, 1e-3, 45));
  }
}

Light ReadLight(const toml::table& t, int index, const std::string& baseDir) {
  TableReader r(t, "light.");
  Light l;
  l.name = r.String("name", "light" + std::to_string(index + 1));
  const std::string type = r.Choice("type", "spot", {"spot", "distant", "latlong", "sh"});
  l.distant = type == "distant";
  l.intensity = float(r.Number("intensity", 1, 0, 1e30));
  l.color = r.Vector("color", l.color);
  if (type == "latlong" || type == "sh") {
    l.source = type == "latlong" ? Light::Source::LatLong : Light::Source::ShFile;
    ReadEnvironmentLight(t, r, baseDir, l);
    r.Finish();  // from, to, coneangle, radius are unknown keys here
    return l;
  }
  l.from = r.Vector("from", l.from);
  l.to = r.Vector("to", l.to);
  if (glm::length(l.to - l.from) <= 0)
    throw Problem{t.source(), "light '" + l.name + "': from and to coincide"};
  l.coneAngle = float(r.Number("coneangle", 30, 0.01, 89));
  l.radius = float(r.Number("radius", 0.5, 1e-6, 1e30));
  r.Finish();
  return l;
}

// shLightsOnly: every light is an SH source (RenderSH's transfer then defaults to diffuse).
Pass ReadPass(const std::string& name, const toml::table& t, bool shLightsOnly) {
  TableReader r(t, "pass." + name + ".");
  Pass p;
  p.name = name;
  const std::string kindName = r.String("kind", name);
  const Kind* kind = FindKind(kindName);
  if (!kind) {
    std::string known;
    for (const Kind& k : kKinds) known += std::string(known.empty() ? "" : ", ") + k.name;
    const toml::node* at = t.get("kind");
    throw Problem{at ? at->source() : t.source(),
                  "pass '" + name + "': unknown kind '" + kindName + "' (one of " + known + ")"};
  }
  p.kind = kind->kind;
  const std::string input = r.String("input", kind->defaultInput);
  if (!input.empty()) p.inputs.push_back(input);
  for (const std::string& a : r.Strings("after")) p.inputs.push_back(a);
  const bool bake = p.kind == PassKind::RenderSH || p.kind == PassKind::BakeSHLighting;
  p.shadingRate = float(r.Number("shadingrate", bake ? 10 : 1, 0.01, 1e4));
  p.samples = r.Integer("samples", kind->defaultSamples, 1, 1 << 20);
  p.maxError = float(r.Number("maxerror", p.maxError, 0, 1));
  p.filterRadius = float(r.Number("filterradius", p.filterRadius, 0, 1e30));  // not given: -1
  p.bias = float(r.Number("bias", p.bias, 0, 1e30));
  p.maxDist = float(r.Number("maxdist", p.maxDist, 0, 1e30));
  p.mapSize = r.Integer("mapsize", p.mapSize, 16, 16384);
  p.surface = r.String("surface", "");
  if (p.kind != PassKind::RenderSH && p.kind != PassKind::BakeSHLighting && p.kind != PassKind::MakeSH)
    p.floatImage = r.Choice("format", "tif", {"tif", "exr"}) == "exr";
  if (p.kind == PassKind::PointAO) p.areaShadingRate = float(r.Number("areashadingrate", p.areaShadingRate, 0.01, 1e4));
  if (p.kind == PassKind::RenderSH) p.diffuseTransfer = r.Choice("transfer", shLightsOnly ? "diffuse" : "visibility", {"visibility", "diffuse"}) == "diffuse";
  r.Finish();
  return p;
}

// Passes in an order where every pass comes after its inputs; a missing
// input, one of the wrong kind or a cycle is a Problem at the pass.
std::vector<Pass> InDependencyOrder(std::vector<Pass> passes, const std::map<std::string, toml::source_region>& where) {
  std::map<std::string, const Pass*> byName;
  for (const Pass& p : passes) byName[p.name] = &p;
  for (const Pass& p : passes) {
    for (size_t i = 0; i < p.inputs.size(); ++i) {
      auto it = byName.find(p.inputs[i]);
      if (it == byName.end())
        throw Problem{where.at(p.name), "pass '" + p.name + "' reads pass '" + p.inputs[i] + "', which the file does not define"};
      const char* wanted = KindOf(p.kind).defaultInput;
      if (i == 0 && *wanted && it->second->kind != FindKind(wanted)->kind)
        throw Problem{where.at(p.name), "pass '" + p.name + "' (" + PassKindName(p.kind) + ") needs a " + wanted +
                                            " pass as input, not '" + p.inputs[i] + "' (" +
                                            PassKindName(it->second->kind) + ")"};
    }
  }
  std::vector<Pass> ordered;
  std::map<std::string, int> state;  // 1 visiting, 2 done
  std::function<void(const Pass&, std::vector<std::string>&)> visit = [&](const Pass& p, std::vector<std::string>& path) {
    if (state[p.name] == 2) return;
    path.push_back(p.name);
    if (state[p.name] == 1) {
      std::string cycle;
      for (size_t i = 0; i < path.size(); ++i) cycle += (i ? " -> " : "") + path[i];
      throw Problem{where.at(p.name), "passes depend on each other in a cycle: " + cycle};
    }
    state[p.name] = 1;
    for (const std::string& in : p.inputs) visit(*byName.at(in), path);
    state[p.name] = 2;
    path.pop_back();
    ordered.push_back(p);
  };
  for (const Pass& p : passes) {
    std::vector<std::string> path;
    visit(p, path);
  }
  return ordered;
}

// SH light sources: the baselines draw lights at a position, so they need
// at least one spot or distant light; a diffuse-transfer bake would count
// N.L twice for a spot or distant light (shLight applies it); a map or
// coefficient file must give SH lighting (read here, so that nothing runs).
void CheckLightsSuitPasses(const PassFile& f, const std::map<std::string, toml::source_region>& where,
                           const std::vector<toml::source_region>& lightAt) {
  const bool anyPlaced = std::any_of(f.lights.begin(), f.lights.end(), [](const Light& l) { return !l.Environment(); });
  for (const Pass& p : f.passes) {
    const bool baseline = p.kind == PassKind::AO || p.kind == PassKind::ShadowMap || p.kind == PassKind::PointAO ||
                          p.kind == PassKind::AreaLight;
    if (baseline && !anyPlaced && !f.lights.empty())
      throw Problem{where.at(p.name), "pass '" + p.name + "' (" + PassKindName(p.kind) +
                                          ") draws spot and distant lights only, and every light is latlong or sh"};
    if (p.kind == PassKind::RenderSH && p.diffuseTransfer)
      for (size_t i = 0; i < f.lights.size(); ++i)
        if (!f.lights[i].Environment())
          throw Problem{lightAt[i], "light '" + f.lights[i].name + "' (spot or distant) needs pass '" + p.name +
                                        "' to bake transfer = \"visibility\" (shLight applies N.L itself)"};
  }
  for (size_t i = 0; i < f.lights.size(); ++i)
    if (f.lights[i].Environment())
      if (auto lighting = LightFromEnvironment(f, f.lights[i]); !lighting)
        throw Problem{lightAt[i], "light '" + f.lights[i].name + "': " + lighting.message()};
}

std::string Resolve(const std::string& baseDir, const std::string& path) {
  // Absolute, so the RIB of a pass reads the same files from any folder.
  if (path.empty()) return path;
  return fs::absolute(fs::path(baseDir) / path).lexically_normal().string();
}

std::string ReplaceAll(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

std::string FrameNumber(int frame) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04d", frame);
  return buf;
}

PassFile Read(const std::string& path, const toml::table& root) {
  PassFile f;
  f.path = path;
  f.baseDir = fs::path(path).parent_path().string();
  if (f.baseDir.empty()) f.baseDir = ".";
  TableReader top(root, "");
  const toml::node* sceneNode = top.Get("scene");
  if (!sceneNode) throw Problem{root.source(), "no [scene] table"};
  const toml::table& scene = TableAt(sceneNode, "scene");
  TableReader s(scene, "scene.");
  f.scene = s.String("name", fs::path(path).stem().string());
  if (f.scene.empty() || f.scene.find('/') != std::string::npos)
    throw Problem{scene.source(), "scene.name: '" + f.scene + "' cannot be part of a file name"};
  f.geometry = s.Strings("geometry");
  if (f.geometry.empty()) throw Problem{scene.source(), "scene.geometry: no geometry archive named"};
  for (std::string& g : f.geometry) g = Resolve(f.baseDir, g);
  f.outputDir = Resolve(f.baseDir, s.String("output", f.scene + "-passes"));
  f.naming = s.String("naming", f.naming);
  if (f.naming.find("$PASS") == std::string::npos || f.naming.find("$FRAME") == std::string::npos ||
      f.naming.find('/') != std::string::npos)
    throw Problem{scene.get("naming")->source(), "scene.naming: must contain $PASS and $FRAME and no '/'"};
  if (const std::vector<double> frames = s.Numbers("frames", 2); !frames.empty()) {
    f.firstFrame = int(frames[0]);
    f.lastFrame = int(frames[1]);
    if (f.firstFrame != frames[0] || f.lastFrame != frames[1] || f.firstFrame < 0 || f.lastFrame < f.firstFrame ||
        f.lastFrame > 99999)
      throw Problem{scene.get("frames")->source(), "scene.frames: expected [first, last], 0 <= first <= last"};
  }
  if (const std::vector<double> res = s.Numbers("resolution", 2); !res.empty()) {
    f.width = int(res[0]);
    f.height = int(res[1]);
    if (f.width != res[0] || f.height != res[1] || f.width < 1 || f.height < 1 || f.width > 16384 || f.height > 16384)
      throw Problem{scene.get("resolution")->source(), "scene.resolution: expected [width, height], 1..16384"};
  }
  f.surface = s.String("surface", f.surface);
  if (const toml::node* cam = s.Get("camera")) {
    TableReader c(TableAt(cam, "scene.camera"), "scene.camera.");
    // "look-from"/"look-at" as on the tools' command lines; "lookfrom" and
    // "lookat" stay accepted.
    f.lookFrom = c.Vector(c.Get("look-from") ? "look-from" : "lookfrom", f.lookFrom);
    f.lookAt = c.Vector(c.Get("look-at") ? "look-at" : "lookat", f.lookAt);
    f.up = c.Vector("up", f.up);
    f.fov = float(c.Number("fov", f.fov, 0.1, 179));
    c.Finish();
    const Vec3 view = f.lookAt - f.lookFrom;
    if (glm::length(view) <= 0 || glm::length(glm::cross(view, f.up)) <= 1e-6f * glm::length(view) * glm::length(f.up))
      throw Problem{cam->source(), "scene.camera: look-from equals look-at, or up is parallel to the view"};
  }
  s.Finish();

  std::vector<toml::source_region> lightAt;
  if (const toml::node* lights = top.Get("light")) {
    const toml::array* a = lights->as_array();
    if (!a) throw Problem{lights->source(), "light: expected [[light]] tables"};
    std::set<std::string> names;
    for (const toml::node& n : *a) {
      f.lights.push_back(ReadLight(TableAt(&n, "light"), int(f.lights.size()), f.baseDir));
      lightAt.push_back(n.source());
      if (!names.insert(f.lights.back().name).second)
        throw Problem{n.source(), "light '" + f.lights.back().name + "' is named twice"};
    }
  }
  const bool shLightsOnly = !f.lights.empty() && std::all_of(f.lights.begin(), f.lights.end(), [](const Light& l) { return l.Environment(); });
  std::map<std::string, toml::source_region> where;
  if (const toml::node* passes = top.Get("pass")) {
    // In the order of the file (toml++ keeps a table's keys sorted), so
    // independent passes run as a person listed them.
    std::vector<std::pair<const toml::key*, const toml::node*>> inFileOrder;
    for (const auto& [key, node] : TableAt(passes, "pass")) inFileOrder.push_back({&key, &node});
    std::sort(inFileOrder.begin(), inFileOrder.end(), [](const auto& a, const auto& b) {
      return a.first->source().begin < b.first->source().begin;
    });
    for (const auto& [keyPointer, nodePointer] : inFileOrder) {
      const toml::key& key = *keyPointer;
      const toml::node& node = *nodePointer;
      const std::string name(key.str());
      if (name.empty() || name.find_first_of("/.$ ") != std::string::npos)
        throw Problem{key.source(), "pass '" + name + "': a pass name is part of file names (no '/', '.', '$', ' ')"};
      f.passes.push_back(ReadPass(name, TableAt(&node, "pass." + name), shLightsOnly));
      where[name] = key.source();
    }
  }
  if (f.passes.empty()) throw Problem{root.source(), "no [pass.NAME] tables"};
  top.Finish();
  f.passes = InDependencyOrder(std::move(f.passes), where);
  for (const Pass& p : f.passes)
    if (p.kind != PassKind::RenderSH && p.kind != PassKind::PointAO && f.lights.empty())
      throw Problem{where.at(p.name), "pass '" + p.name + "' (" + PassKindName(p.kind) + ") needs a [[light]]"};
  CheckLightsSuitPasses(f, where, lightAt);
  return f;
}

}  // namespace

const char* PassKindName(PassKind kind) { return KindOf(kind).name; }

const Pass* PassFile::Find(const std::string& name) const {
  for (const Pass& p : passes)
    if (p.name == name) return &p;
  return nullptr;
}

std::string PassFile::Geometry(size_t i, int frame) const { return ReplaceAll(geometry[i], "$FRAME", FrameNumber(frame)); }

std::string PassFile::Output(const std::string& pass, const std::string& light, int frame, const std::string& ext) const {
  std::string name = ReplaceAll(naming, "$SCENE", scene);
  name = ReplaceAll(name, "$PASS", light.empty() ? pass : pass + "." + light);
  name = ReplaceAll(name, "$FRAME", FrameNumber(frame));
  return (fs::path(outputDir) / (name + ext)).string();
}

Expected<PassFile> LoadPassFile(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return MakeError(path + ": no such pass file");
  try {
    const toml::table root = toml::parse_file(path);
    PassFile f = Read(path, root);
    for (size_t i = 0; i < f.geometry.size(); ++i)
      for (int frame = f.firstFrame; frame <= f.lastFrame; ++frame)
        if (!fs::is_regular_file(f.Geometry(i, frame), ec))
          return MakeError(path + ": scene.geometry: " + f.Geometry(i, frame) + ": no such file");
    return f;
  } catch (const toml::parse_error& e) {
    return MakeError(SourceLocation{path, int(e.source().begin.line), int(e.source().begin.column)},
                     OneLine(std::string(e.description())));
  } catch (const Problem& p) {
    return MakeError(SourceLocation{path, int(p.where.begin.line), int(p.where.begin.column)}, p.what);
  }
}

}  // namespace shl::shpass
