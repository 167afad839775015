shl_add_fuzz_target(fuzz_texture
  SOURCES fuzz_texture.cpp
  DEPS shl_imageio
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus
  SECONDS 15 RUNS 20000)
