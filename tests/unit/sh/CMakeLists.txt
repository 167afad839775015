shl_add_unit_test(sh
  SOURCES basis_test.cpp sampling_test.cpp projection_test.cpp rotation_test.cpp
          irradiance_test.cpp envmap_test.cpp
  DEPS shl_sh shl_imageio)

# The SH tools: shfacts prints the expected constants; shenv fails cleanly.
if(TARGET shfacts)
  add_test(NAME shfacts_constants COMMAND shfacts)
  set_tests_properties(shfacts_constants PROPERTIES LABELS sh
    PASS_REGULAR_EXPRESSION "expected 2 sqrt\\(pi\\) = 3.54490770   quadrature 3.54490770")
endif()
if(TARGET shenv)
  add_test(NAME shenv_missing_map COMMAND shenv ${CMAKE_CURRENT_BINARY_DIR}/no-such-map.exr)
  set_tests_properties(shenv_missing_map PROPERTIES LABELS sh
    PASS_REGULAR_EXPRESSION "^shenv: .*no-such-map.exr")
endif()
