// The "hitsides" option of occlusion() and indirectdiffuse(), ray-traced
// (raytracing.cpp) and point-based (pointocclusion.cpp) alike: which sides
// of a surface block. One parser, so both spell and refuse it the same way.
#pragma once

#include <string>
#include <vector>

#include "renderer/reyes/raysampling.h"
#include "renderer/sl/vm.h"
#include "util/error.h"

namespace shl::reyes {

enum class HitSides { Both, Front, Back };

// "both" (the default when absent), "front" or "back"; anything else is an
// error naming the value.
inline Expected<HitSides> ReadHitsides(const std::vector<sl::NamedArg>& options) {
  const std::string side = StringOption(options, "hitsides", "both");
  if (side == "both") return HitSides::Both;
  if (side == "front") return HitSides::Front;
  if (side == "back") return HitSides::Back;
  return MakeError("\"hitsides\" \"" + side + "\" is not one of front, back, both");
}

}  // namespace shl::reyes
