shl_add_library(brickmap
  SOURCES channel.cpp build.cpp bkmfile.cpp store.cpp brickmap.cpp
  PUBLIC_DEPS shl_util
  PRIVATE_DEPS ZLIB::ZLIB)
