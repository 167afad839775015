// The shared texture cache's counters (OpenImageIO's ImageCache statistics)
// plus those of the textures read natively (util/nativetexture.h: each
// file read whole, its tiles or strips counted as tiles), for end-of-frame
// statistics. All zero while no texture has been touched.
#pragma once

#include <cstdint>

namespace shl {

struct TextureCacheStats {
  int64_t filesOpened = 0;   // distinct texture files opened so far
  int64_t tilesRead = 0;     // tiles created (read from files) so far
  int64_t bytesRead = 0;     // uncompressed pixel bytes read from files so far
  int64_t memoryBytes = 0;   // what the cache holds now
  double ioSeconds = 0;      // spent reading files so far
};

TextureCacheStats TextureCacheStatistics();

}  // namespace shl
