shl_add_fuzz_target(fuzz_mesh
  SOURCES fuzz_mesh.cpp
  DEPS shl_raytrace
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus
  SECONDS 15)
