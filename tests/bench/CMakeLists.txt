# Google Benchmark programs, one per area: bench_<area>.cpp. They are built by
# the normal build and run by hand or by scripts/bench (never by ctest: timing
# is not a pass/fail criterion on shared machines).
file(GLOB shl_bench_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f IN LISTS shl_bench_lists)
  include(${f})
endforeach()
