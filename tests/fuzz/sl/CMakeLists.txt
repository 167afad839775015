shl_add_fuzz_target(fuzz_sl SOURCES fuzz_sl.cpp DEPS shl_sl
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus SECONDS 15)
