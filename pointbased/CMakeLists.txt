# Point-based occlusion and colour bleeding from baked disk clouds (no Embree).
shl_add_library(pointbased
  SOURCES surfeltree.cpp raster.cpp pointbased.cpp
    gridshading.cpp
  PUBLIC_DEPS shl_util shl_ptc
  PRIVATE_DEPS shl_sh)
