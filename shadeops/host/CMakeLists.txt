# The plugin host: loads shadeop DSOs (classic table and iterator API) and
# runs them over grids for the shading-language VM.
shl_add_library(shadeophost
  SOURCES prototype.cpp shadeophost.cpp call.cpp
  PUBLIC_DEPS shl_util
  PRIVATE_DEPS shl_shadeopapi ${CMAKE_DL_LIBS})
