shl_add_library(ptc
  SOURCES ptcfile.cpp ptcio.cpp pointcloud.cpp ptclookup.cpp ptccamera.cpp
  PUBLIC_DEPS shl_util
  PRIVATE_DEPS ZLIB::ZLIB nanoflann::nanoflann)
# Third-party code includes <pointcloud.h> directly, as with PRMan.
target_include_directories(shl_ptc PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/shlight/ptc>)
