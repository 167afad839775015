shl_add_benchmark(bench_ptc SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_ptc.cpp DEPS shl_ptc)
