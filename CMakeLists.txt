cmake_minimum_required(VERSION 3.25)
project(shlight VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Spherical-harmonic lighting for RenderMan-style pipelines")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# Every library is linked into the shadeop DSO, so all code is position independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SHL_FUZZ "Build only the libraries and the libFuzzer targets (needs clang)" OFF)
option(SHL_BUILD_TESTS "Build unit tests and benchmarks" ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(cmake/shlight.cmake)

# Third-party dependencies: all are Debian 12 packages (scripts/install-deps).
find_package(TBB REQUIRED)
find_package(glm REQUIRED)
find_package(fmt REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenImageIO REQUIRED)
include(cmake/shlightFixOpenImageIO.cmake)
find_package(OpenEXR REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(nanoflann REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(assimp REQUIRED)
find_package(CLI11 REQUIRED)
# OpenSubdiv (libosd-dev): Debian's OpenSubdivConfig.cmake names static
# libraries the package does not ship, so find the shared one directly
# (its headers are in /usr/include/opensubdiv).
find_library(SHL_OPENSUBDIV_LIBRARY osdCPU REQUIRED)
find_path(SHL_OPENSUBDIV_INCLUDE_DIR opensubdiv/version.h REQUIRED)
if(SHL_BUILD_TESTS AND NOT SHL_FUZZ)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  enable_testing()
endif()
if(SHL_FUZZ)
  enable_testing()
  # Instrument every library for coverage and sanitizers, not only the fuzz
  # harnesses, so libFuzzer sees the branches of the readers it exercises.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Modules in the order of the DAG in DESIGN.md. A module directory that does
# not exist yet is skipped, so modules can land independently.
set(SHL_LIBRARY_MODULES
  util
  shadeops/sh
  ptc
  brickmap
  pointbased
  raytrace
  shadeops/api
  shadeops/host
  renderer/ri
  renderer/sl
  renderer/reyes
  pipeline
  shadeops/dso)
foreach(dir IN LISTS SHL_LIBRARY_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    if(SHL_FUZZ)
      # The fuzz build compiles only what its targets link.
      add_subdirectory(${dir} EXCLUDE_FROM_ALL)
    else()
      add_subdirectory(${dir})
    endif()
  endif()
endforeach()

if(NOT SHL_FUZZ)
  # Tools: every tools/<exe>/ with a CMakeLists.txt (tools/common first).
  add_subdirectory(tools/common)
  # CONFIGURE_DEPENDS: a module, tool or test added by a merge is picked up
  # by the next build of an existing build tree, not only by a fresh one.
  file(GLOB shl_tool_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*/CMakeLists.txt)
  foreach(list IN LISTS shl_tool_lists)
    get_filename_component(dir ${list} DIRECTORY)
    if(NOT dir MATCHES "/common$")
      add_subdirectory(${dir})
    endif()
  endforeach()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/CMakeLists.txt)
    add_subdirectory(shaders)
  endif()
  if(SHL_BUILD_TESTS)
    add_subdirectory(tests)
  endif()
else()
  add_subdirectory(tests/fuzz)
  # The shading-language unit tests also build and run here, under ASan and
  # UBSan (undefined behaviour is fatal), so `make test` catches memory
  # errors in the compiler and VM that pass in the normal build. (The RIB
  # tests are not here: some run catrib, which this build does not make.)
  find_package(GTest REQUIRED)
  add_subdirectory(tests/unit/sl)
endif()

# Package config so another renderer can find_package(shlight).
configure_package_config_file(cmake/shlightConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/shlightConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shlight)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/shlightConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(EXPORT shlightTargets NAMESPACE shlight::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shlight)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/shlightConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/shlightConfigVersion.cmake
              cmake/shlightFixOpenImageIO.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shlight)
