# Shared code of the SH pipeline tools (meshtoptc, shbake, shrelight): the
# bake camera, the bake itself, the relight, point-cloud plumbing. A static
# library so the tests and the benchmark run exactly what the tools run.
add_library(shl_shpipeline STATIC camera.cpp bake.cpp cloudio.cpp relight.cpp)
target_include_directories(shl_shpipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shl_shpipeline PUBLIC shl_raytrace shl_sh shl_ptc shl_imageio shl_util)
target_compile_options(shl_shpipeline PRIVATE ${SHL_WARNINGS})
