shl_add_fuzz_target(fuzz_bkm SOURCES fuzz_bkm.cpp DEPS shl_brickmap
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus SECONDS 15)
