#include "renderer/reyes/channels.h"

#include <sstream>

namespace shl::reyes {
namespace {

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\n"), b = s.find_last_not_of(" \t\n");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

int TypeComps(const std::string& type) {
  if (type == "float") return 1;
  if (type == "color" || type == "point" || type == "vector" || type == "normal") return 3;
  return 0;
}

// The shading globals a display may name without declaring them.
bool GlobalDecl(const std::string& name, ChannelDecl* out) {
  static const std::map<std::string, std::string> kGlobals = {
      {"Ci", "color"},    {"Oi", "color"},    {"Cs", "color"}, {"Os", "color"}, {"P", "point"},
      {"N", "normal"},    {"Ng", "normal"},   {"I", "vector"}, {"dPdu", "vector"}, {"dPdv", "vector"},
      {"s", "float"},     {"t", "float"},     {"u", "float"},  {"v", "float"},  {"du", "float"},
      {"dv", "float"}};
  auto it = kGlobals.find(name);
  if (it == kGlobals.end()) return false;
  *out = {name, it->second, TypeComps(it->second)};
  return true;
}

// The standard modes, letter by letter: r g b (colour), a, z.
bool StandardMode(const std::string& m, std::vector<OutputChannel>& out) {
  static const char* kModes[] = {"rgb", "rgba", "rgbz", "rgbaz", "a", "z", "az"};
  bool known = false;
  for (const char* k : kModes) known |= m == k;
  if (!known) return false;
  for (char c : m) {
    OutputChannel ch;
    if (c == 'a') ch.kind = OutputChannel::Alpha, ch.fileName = "A";
    else if (c == 'z') ch.kind = OutputChannel::Depth, ch.fileName = "Z";
    else ch.kind = OutputChannel::Color, ch.comp = int(std::string("rgb").find(c)), ch.fileName = std::string(1, char(std::toupper(c)));
    out.push_back(ch);
  }
  return true;
}

void AddAov(const ChannelDecl& d, std::vector<OutputChannel>& out) {
  static const char* kColor[] = {"R", "G", "B"};
  static const char* kSpatial[] = {"X", "Y", "Z"};
  for (int k = 0; k < d.comps; ++k) {
    OutputChannel ch;
    ch.kind = OutputChannel::Aov, ch.comp = k, ch.var = d;
    ch.fileName = d.comps == 1 ? d.name : d.name + "." + (d.type == "color" ? kColor[k] : kSpatial[k]);
    out.push_back(ch);
  }
}

}  // namespace

Expected<ChannelDecl> ParseChannelDecl(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  if (words.empty()) return MakeError("empty channel declaration");
  ChannelDecl d;
  d.name = words.back();
  words.pop_back();
  if (!words.empty() && (words[0] == "varying" || words[0] == "uniform" || words[0] == "vertex" || words[0] == "constant"))
    words.erase(words.begin());
  if (words.size() != 1) return MakeError("channel \"" + text + "\": expected \"[class] type name\"");
  d.type = words[0];
  d.comps = TypeComps(d.type);
  if (d.comps == 0) return MakeError("channel \"" + text + "\": type \"" + d.type + "\" (float, color, point, vector, normal)");
  return d;
}

Expected<std::vector<OutputChannel>> ParseDisplayMode(const std::string& mode,
                                                      const std::map<std::string, ChannelDecl>& declared) {
  std::vector<OutputChannel> out;
  std::stringstream in(mode);
  for (std::string entry; std::getline(in, entry, ',');) {
    entry = Trim(entry);
    if (entry.empty()) continue;
    if (StandardMode(entry, out)) continue;
    ChannelDecl d;
    if (entry.find_first_of(" \t") != std::string::npos) {
      auto parsed = ParseChannelDecl(entry);
      if (!parsed) return parsed.status();
      d = *parsed;
      if (auto it = declared.find(d.name); it != declared.end() && it->second.comps == d.comps) d = it->second;
    } else if (auto it = declared.find(entry); it != declared.end()) {
      d = it->second;
    } else if (!GlobalDecl(entry, &d)) {
      return MakeError("channel \"" + entry + "\" is not declared (DisplayChannel \"color " + entry +
                       "\", or inline: \"color " + entry + "\")");
    }
    AddAov(d, out);
  }
  if (out.empty()) return MakeError("display mode \"" + mode + "\" has no channels");
  return out;
}

bool AovLayout::Add(const ChannelDecl& var) {
  for (const ChannelDecl& v : vars)
    if (v.name == var.name) return v.comps == var.comps;
  vars.push_back(var);
  offsets.push_back(comps);
  comps += var.comps;
  return true;
}

int AovLayout::Offset(const std::string& name, int comp) const {
  for (size_t i = 0; i < vars.size(); ++i)
    if (vars[i].name == name) return offsets[i] + comp;
  return -1;
}

}  // namespace shl::reyes
