shl_add_benchmark(bench_ri SOURCES bench_ri.cpp DEPS shl_ri)
