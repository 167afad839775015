# pipeline: the cores of the SH pipeline shared by the tools (meshtoptc,
# shbake, shrelight, shpass, the farm front end): the bake camera, the bake
# itself, the relight, point-cloud plumbing. A module of its own below tools/,
# so no tool reaches into another tool's folder, and the tests and the
# benchmark run exactly what the tools run.
shl_add_library(pipeline
  SOURCES camera.cpp bake.cpp cloudio.cpp relight.cpp dominantlight.cpp
  PUBLIC_DEPS shl_raytrace shl_sh shl_ptc shl_imageio shl_util)
# The library's name before it moved out of tools/, for branches that still
# link it by that name.
add_library(shl_shpipeline ALIAS shl_pipeline)
