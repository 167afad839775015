shl_add_library(util
  SOURCES error.cpp progress.cpp parallel.cpp atomicfile.cpp filecheck.cpp bytesource.cpp
  PUBLIC_DEPS TBB::tbb glm::glm
  PRIVATE_DEPS ZLIB::ZLIB)

# The one image I/O boundary: OpenImageIO / OpenEXR appear only here.
shl_add_library(imageio
  SOURCES imageio.cpp texture.cpp maketexture.cpp
  PUBLIC_DEPS shl_util
  PRIVATE_DEPS OpenImageIO::OpenImageIO)
