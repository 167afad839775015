# Unit tests: tests/unit/<module>/ (one GoogleTest executable per module),
# benchmarks: tests/bench/, fuzz harness replays: tests/fuzz/.
file(GLOB_RECURSE shl_test_lists ${CMAKE_CURRENT_SOURCE_DIR}/unit/*/CMakeLists.txt)
foreach(list IN LISTS shl_test_lists)
  get_filename_component(dir ${list} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
add_subdirectory(fuzz)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regress/CMakeLists.txt)
  add_subdirectory(regress)
endif()
