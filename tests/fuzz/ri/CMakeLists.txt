shl_add_fuzz_target(fuzz_ri SOURCES fuzz_ri.cpp DEPS shl_ri
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus SECONDS 20)
