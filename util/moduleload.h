// Internal to shl_imageio: where the modules loaded at run time (the image
// module of util/imagemodule.h, the EXR module of util/exrwrite.h) are
// looked for, in order:
//   $<envVar> (a path to the file), if set;
//   for a binary inside the build tree: the build's lib/ directory;
//   otherwise beside the binary that links shl_imageio (found with dladdr),
//   then <libdir>/shlight/ relative to the binary's directory, then the
//   absolute install path.
#pragma once

#include <string>
#include <vector>

namespace shl {

std::vector<std::string> ModuleCandidates(const std::string& fileName, const char* envVar);

}  // namespace shl
