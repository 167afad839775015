// Placeholder until the SH library lands: prints the tool banner.
#include <cstdio>

#include "tools/common/toolmain.h"

int main(int argc, char** argv) {
  shl::Tool tool("shfacts", "Print spherical-harmonic facts a user can check");
  return tool.Run(argc, argv, [] {
    std::printf("shlight SH library not built yet\n");
    return 0;
  });
}
