shl_add_benchmark(bench_pointbased SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_pointbased.cpp DEPS shl_pointbased)
