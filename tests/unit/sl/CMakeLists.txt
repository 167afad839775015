set(shl_sl_test_sources parser_test.cpp vm_test.cpp compiler_test.cpp builtins_test.cpp shortcircuit_test.cpp message_test.cpp typedplugin_test.cpp gather_test.cpp gatherwide_test.cpp)
# Plugin calls through the shadeop host with shadeop_sh.so, when it is built
# (not in the sanitized fuzz build, which would have to build the DSO too).
if(TARGET shadeop_sh AND NOT SHL_FUZZ)
  list(APPEND shl_sl_test_sources plugin_test.cpp gatherwide_plugin_test.cpp)
endif()
list(APPEND shl_sl_test_sources texturing_test.cpp bake3d_test.cpp shaderlibrary_test.cpp hardening_test.cpp)
list(APPEND shl_sl_test_sources texturemake_test.cpp)
# The compiler as a user runs it, when the tool is built (not in the fuzz build).
if(TARGET shsl)
  list(APPEND shl_sl_test_sources shsl_test.cpp)
endif()
shl_add_unit_test(sl SOURCES ${shl_sl_test_sources} DEPS shl_sl shl_shadeophost shl_imageio shl_ptc shl_brickmap)
if(TARGET shsl)
  add_dependencies(sl_test shsl)
endif()
if(TARGET shadeop_sh AND NOT SHL_FUZZ)
  add_dependencies(sl_test shadeop_sh)
  target_compile_definitions(sl_test PRIVATE SHL_DSO_DIR="$<TARGET_FILE_DIR:shadeop_sh>")
endif()

# A test plugin for compile-time prototypes, built against the public plugin
# headers only, in its own directory (the compiler's plugin path in the test).
set(shl_sl_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
add_library(sltyped MODULE plugins/sltyped.cpp)
target_link_libraries(sltyped PRIVATE shl_shadeopapi)
set_target_properties(sltyped PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${shl_sl_plugin_dir})
target_compile_options(sltyped PRIVATE -Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers)
add_dependencies(sl_test sltyped)
target_compile_definitions(sl_test PRIVATE SHL_SL_PLUGIN_DIR="${shl_sl_plugin_dir}")
shl_add_unit_test(sl_compat SOURCES compat_test.cpp DEPS shl_sl shl_shadeophost shl_imageio shl_ptc shl_brickmap)
# --- gather6: the SIMD lane loops of wide gather bodies and normalize() against the scalar loops
shl_add_unit_test(sl_gatherlanes SOURCES gatherlanes_test.cpp DEPS shl_sl)
