# Fuzz targets: one subdirectory (or file group) per reader/parser module.
# In the SHL_FUZZ=ON build (clang) each becomes a libFuzzer binary fuzzed for
# a bounded time by ctest; in the normal build each replays its seed corpus.
file(GLOB shl_fuzz_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS shl_fuzz_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
