shl_add_library(brickmap
  SOURCES channel.cpp build.cpp bkmfile.cpp store.cpp brickmap.cpp ptcinput.cpp
  PUBLIC_DEPS shl_util shl_ptc
  PRIVATE_DEPS ZLIB::ZLIB)
