# The bake against raw Embree occlusion rays for the same rays (issue 5).
shl_add_benchmark(bench_raytrace SOURCES bench_raytrace.cpp DEPS shl_pipeline)
target_compile_definitions(bench_raytrace PRIVATE SHL_BINARY_DIR="${PROJECT_BINARY_DIR}")
