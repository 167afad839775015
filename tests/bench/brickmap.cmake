shl_add_benchmark(bench_brickmap SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bench_brickmap.cpp DEPS shl_brickmap)
