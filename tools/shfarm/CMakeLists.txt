# shfarm: Slurm job arrays of shbake shards and shrender strips. The planning
# and merging arithmetic is a library of its own so its unit test runs it.
add_library(shl_farmplan STATIC farmplan.cpp)
target_include_directories(shl_farmplan PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shl_farmplan PUBLIC shl_imageio shl_util)
target_compile_options(shl_farmplan PRIVATE ${SHL_WARNINGS})
shl_add_tool(shfarm SOURCES shfarm.cpp farmshell.cpp farmfolder.cpp farmbake.cpp farmrender.cpp farmpass.cpp
  DEPS shl_farmplan shl_ptc)
