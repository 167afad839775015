# Renders are slow next to parsing (a few hundred inputs per second at best),
# so the fixed-seed run asks for few inputs.
shl_add_fuzz_target(fuzz_render SOURCES fuzz_render.cpp DEPS shl_reyes
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus SECONDS 30 RUNS 300)
target_compile_definitions(fuzz_render PRIVATE SHL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
