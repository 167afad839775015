# What every command-line tool shares, run on the real binaries: --version,
# --threads, exit code 2 for every refused option (NaN included), readable
# range messages, and where summaries go (stdout, -q silences them).
shl_add_unit_test(tools SOURCES options_test.cpp DEPS shl_imageio)
add_dependencies(tools_test ptcinfo ptcmerge ptcview shbake shrelight meshtoptc shenv shfit brickmake bkminfo
  bkmview catrib shsl shfacts shtxmake)
target_compile_definitions(tools_test PRIVATE SHL_TEST_VERSION="${PROJECT_VERSION}")
shl_add_unit_test(shtxmake SOURCES shtxmake_test.cpp DEPS shl_imageio)
add_dependencies(shtxmake_test shtxmake)
# The examples' quality tools: shref (path-traced reference) and shdiff.
shl_add_unit_test(reference SOURCES reference_test.cpp DEPS shl_imageio)
add_dependencies(reference_test shref shdiff shrender meshrefine)
