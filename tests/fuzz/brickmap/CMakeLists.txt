# The brick map sources are compiled into the target (not linked from
# shl_brickmap) so that libFuzzer instruments them, with checksums off so
# mutations reach the structural checks behind them.
set(bkm_dir ${PROJECT_SOURCE_DIR}/brickmap)
shl_add_fuzz_target(fuzz_bkm
  SOURCES fuzz_bkm.cpp ${bkm_dir}/channel.cpp ${bkm_dir}/bkmfile.cpp ${bkm_dir}/store.cpp ${bkm_dir}/brickmap.cpp
  DEPS shl_util ZLIB::ZLIB
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus SECONDS 15 RUNS 400000)
target_compile_definitions(fuzz_bkm PRIVATE SHL_BKM_FUZZING)
