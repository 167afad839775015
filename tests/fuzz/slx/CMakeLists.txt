shl_add_fuzz_target(fuzz_slx SOURCES fuzz_slx.cpp DEPS shl_sl
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus SECONDS 15 RUNS 90000)
