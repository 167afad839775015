# Plugin call overhead: shadeop_sh through the host (iterator API per grid,
# classic API per point) against the same arithmetic called directly.
if(TARGET shadeop_sh)
  shl_add_benchmark(bench_shadeops SOURCES bench_shadeops.cpp DEPS shl_shadeophost shl_sh)
  add_dependencies(bench_shadeops shadeop_sh)
  target_compile_definitions(bench_shadeops PRIVATE SHL_DSO_DIR="$<TARGET_FILE_DIR:shadeop_sh>")
endif()
