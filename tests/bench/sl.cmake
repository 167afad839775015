shl_add_benchmark(bench_sl SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_sl.cpp DEPS shl_sl)
