# Renders are slow next to parsing (about 9 inputs per second under ASan),
# so the fixed-seed run asks for few.
shl_add_fuzz_target(fuzz_render SOURCES fuzz_render.cpp DEPS shl_reyes
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus SECONDS 40 RUNS 300)
target_compile_definitions(fuzz_render PRIVATE SHL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
