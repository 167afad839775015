shl_add_benchmark(bench_sltex SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_sltex.cpp DEPS shl_sl shl_imageio)
