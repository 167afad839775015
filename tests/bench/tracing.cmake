# shrender's tracing shadeops (occlusion, gather, trace) against raw Embree
# on the same triangles and ray generator, in the same run (issue 13).
shl_add_benchmark(bench_tracing SOURCES bench_tracing.cpp DEPS shl_reyes shl_imageio)
target_compile_definitions(bench_tracing PRIVATE SHL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
