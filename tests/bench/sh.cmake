shl_add_benchmark(bench_sh SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_sh.cpp DEPS shl_sh)
