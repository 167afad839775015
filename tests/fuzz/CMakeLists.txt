# Fuzz targets: one subdirectory (or file group) per reader/parser module.
# In the SHL_FUZZ=ON build (clang) each becomes a libFuzzer binary fuzzed for
# a bounded time by ctest; in the normal build each replays its seed corpus.
file(GLOB shl_fuzz_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(list IN LISTS shl_fuzz_lists)
  get_filename_component(dir ${list} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
