shl_add_fuzz_target(fuzz_ptc
  SOURCES fuzz_ptc.cpp
  DEPS shl_ptc
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus
  SECONDS 15 RUNS 150000)
