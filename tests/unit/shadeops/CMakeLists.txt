# Test plugins: built only against the public plugin headers (shl_shadeopapi),
# as loadable modules in their own directory, which the tests use as the
# shader search path.
set(shl_test_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
foreach(p testclassic testiter)
  file(GLOB src ${CMAKE_CURRENT_SOURCE_DIR}/plugins/${p}.*)
  add_library(${p} MODULE ${src})
  target_link_libraries(${p} PRIVATE shl_shadeopapi)
  set_target_properties(${p} PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden
    CXX_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY ${shl_test_plugin_dir})
  target_compile_options(${p} PRIVATE -Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers)
endforeach()
set_target_properties(testclassic PROPERTIES C_STANDARD 11)

# Appendix C.4-shaped source: also uses the Ptc API (pointcloud.h), linked in.
add_library(thesisstyle MODULE plugins/thesisstyle.cpp)
target_link_libraries(thesisstyle PRIVATE shl_shadeopapi shl_ptc)
set_target_properties(thesisstyle PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${shl_test_plugin_dir})
target_link_options(thesisstyle PRIVATE -Wl,--exclude-libs,ALL)

set(shl_shadeops_test_sources host_test.cpp prototype_test.cpp)
set(shl_shadeops_test_deps shl_shadeophost shl_shadeopapi ${CMAKE_DL_LIBS})
# shadeop_sh.so against shadeops/sh, once the DSO is part of the build.
if(TARGET shadeop_sh)
  list(APPEND shl_shadeops_test_sources dso_test.cpp)
  list(APPEND shl_shadeops_test_deps shl_sh shl_ptc)
endif()
shl_add_unit_test(shadeops SOURCES ${shl_shadeops_test_sources} DEPS ${shl_shadeops_test_deps})
add_dependencies(shadeops_test testclassic testiter thesisstyle)
target_compile_definitions(shadeops_test PRIVATE SHL_TEST_PLUGIN_DIR="${shl_test_plugin_dir}")
if(TARGET shadeop_sh)
  add_dependencies(shadeops_test shadeop_sh)
  target_compile_definitions(shadeops_test PRIVATE SHL_DSO_DIR="$<TARGET_FILE_DIR:shadeop_sh>")
endif()
