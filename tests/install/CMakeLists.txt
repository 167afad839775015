add_test(NAME install_find_package
  COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
          -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run-install-test.cmake)
set_tests_properties(install_find_package PROPERTIES LABELS install TIMEOUT 600)
