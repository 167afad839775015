shl_add_fuzz_target(fuzz_shadeop_prototype
  SOURCES prototype_fuzz.cpp
  DEPS shl_shadeophost
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus
  SECONDS 15 RUNS 300000)
