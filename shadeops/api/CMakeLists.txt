# Public plugin headers (no code). The include directory is this directory
# itself, so plugins written for other renderers keep writing
# #include "RslPlugin.h", "shadeop.h", "rx.h".
add_library(shl_shadeopapi INTERFACE)
add_library(shlight::shadeopapi ALIAS shl_shadeopapi)
target_include_directories(shl_shadeopapi INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/shlight/shadeops/api>)
set_target_properties(shl_shadeopapi PROPERTIES EXPORT_NAME shadeopapi)
install(TARGETS shl_shadeopapi EXPORT shlightTargets)
install(FILES rx.h shadeop.h RslPlugin.h RixInterfaces.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shlight/shadeops/api)
