// Display channels: what a Display's mode names, parsed once at the
// request. Besides the standard modes (rgb, rgba, rgbz, rgbaz, a, z, az)
// a mode may list arbitrary output variables, separated by commas: inline
// declarations ("color _occlusion", "varying float myvar"), names declared
// earlier by DisplayChannel, and the shading globals (Ci, Oi, Cs, Os, P, N,
// Ng, I, dPdu, dPdv, s, t, u, v, du, dv). The surface shader's output
// variable (or the global) of that name is sampled and filtered like Ci.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "renderer/reyes/filter.h"
#include "util/error.h"

namespace shl::reyes {

// Quantize "rgba" (and a display's or channel's "quantize"/"dither").
struct Quantize {
  float one = 255, min = 0, max = 255, dither = 0.5f;  // one == 0: floats
  // The integer 0.0 maps to (PRMan's "quantize" [zero one min max]): values
  // go to round(zero + v (one - zero) + dither), clamped to [min, max].
  float zero = 0;
};

// A declared output variable: its name and components (1 float, 3 for
// colours, points, vectors and normals).
struct ChannelDecl {
  std::string name;
  std::string type;  // "float", "color", "point", "vector", "normal"
  int comps = 1;
  // --- features: DisplayChannel's own "quantize" [zero one min max],
  // "dither" and "filter"/"filterwidth", over the display's (or frame's).
  bool quantizeSet = false, ditherSet = false, filterSet = false;
  Quantize quantize;
  float dither = 0;
  PixelFilter filter;
};

// One channel of a display file.
struct OutputChannel {
  enum Kind { Color, Alpha, Depth, Aov } kind = Color;
  int comp = 0;           // Color: 0-2; Aov: the component of the variable
  ChannelDecl var;        // Aov: the variable
  std::string fileName;   // as stored in the file: R G B A Z, _occlusion.R, myvar
};

// The channels of a display mode; fails with the reason for a mode naming
// an undeclared variable or an unknown type. declared: DisplayChannel's
// (an inline declaration of a name DisplayChannel declared with as many
// components takes its quantize, dither and filter too).
Expected<std::vector<OutputChannel>> ParseDisplayMode(const std::string& mode,
                                                      const std::map<std::string, ChannelDecl>& declared);

// Parses a declaration "[class] type name" (DisplayChannel's argument and
// the entries of a mode); fails on an unknown type or an empty name.
Expected<ChannelDecl> ParseChannelDecl(const std::string& text);

// The distinct output variables of a frame's displays, in first-use order,
// with the offset of each among the per-point values the grids carry.
struct AovLayout {
  std::vector<ChannelDecl> vars;
  std::vector<int> offsets;
  int comps = 0;  // all of them
  // Adds var (once); false when a variable of that name with other
  // components is already there.
  bool Add(const ChannelDecl& var);
  // Offset of the component comp of variable name, -1 if absent.
  int Offset(const std::string& name, int comp) const;
};

}  // namespace shl::reyes
