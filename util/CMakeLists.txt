shl_add_library(util
  SOURCES error.cpp progress.cpp parallel.cpp atomicfile.cpp filecheck.cpp bytesource.cpp
  PUBLIC_DEPS TBB::tbb glm::glm
  PRIVATE_DEPS ZLIB::ZLIB)

# The one image I/O boundary: OpenImageIO / OpenEXR appear only in the image
# module, a shared object that shl_imageio loads on first use
# (util/imagemodule.h), so tools that touch no image do not pay for
# OpenImageIO's ~260 shared libraries at start-up, and in the EXR module
# below. TIFF and PNG files are written by shl_imageio itself
# (util/nativeimagewrite.h), without either.
set(SHL_IMAGE_MODULE_DIR ${PROJECT_BINARY_DIR}/lib)
set(SHL_INSTALL_MODULE_DIR ${CMAKE_INSTALL_LIBDIR}/shlight)

# A module that shl_imageio loads at run time: its copy of shl_util stays
# hidden (--exclude-libs), as does everything of its own but the entry
# point, and its references bind to its own definitions: it never
# interposes on the host's shl code, nor the host on it. Every reference is
# resolved at link time, except under the sanitizers (their runtime lives in
# the executable that loads the module).
function(shl_add_runtime_module name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} MODULE ${A_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE shl_util ${A_LIBS})
  target_link_options(${name} PRIVATE -Wl,--exclude-libs,ALL -Wl,-Bsymbolic)
  if(NOT SHL_FUZZ)
    target_link_options(${name} PRIVATE -Wl,--no-undefined)
  endif()
  target_compile_options(${name} PRIVATE ${SHL_WARNINGS})
  set_target_properties(${name} PROPERTIES
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${SHL_IMAGE_MODULE_DIR})
  install(TARGETS ${name} LIBRARY DESTINATION ${SHL_INSTALL_MODULE_DIR})
endfunction()

shl_add_runtime_module(shl_oiio_module
  SOURCES imageio.cpp texture.cpp maketexture.cpp cubedescription.cpp imagemodule_entry.cpp imagewriteplan.cpp
  LIBS OpenImageIO::OpenImageIO)

# OpenEXR, for EXR files written without OpenImageIO (util/exrwrite.h), in
# a module of its own too: linked into every tool it would cost ~15 ms of
# start-up; loaded when an .exr is written it costs that once.
shl_add_runtime_module(shl_exr_module SOURCES exrwrite.cpp LIBS OpenEXR::OpenEXR)

shl_add_library(imageio
  SOURCES imagemodule.cpp colormap.cpp cubedescription.cpp
          imagewriteplan.cpp nativeimagewrite.cpp tiffwrite.cpp pngwrite.cpp moduleload.cpp
          nativetexture.cpp nativetiff.cpp
  PUBLIC_DEPS shl_util
  PRIVATE_DEPS ${CMAKE_DL_LIBS} ZLIB::ZLIB)
add_dependencies(shl_imageio shl_oiio_module shl_exr_module)
file(REAL_PATH ${PROJECT_BINARY_DIR} shl_real_binary_dir)
file(RELATIVE_PATH shl_module_from_bindir ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${SHL_INSTALL_MODULE_DIR})
target_compile_definitions(shl_imageio PRIVATE
  SHL_IMAGE_MODULE_NAME="$<TARGET_FILE_NAME:shl_oiio_module>"
  SHL_EXR_MODULE_NAME="$<TARGET_FILE_NAME:shl_exr_module>"
  SHL_BUILD_DIR="${shl_real_binary_dir}"
  SHL_BUILD_MODULE_DIR="${SHL_IMAGE_MODULE_DIR}"
  SHL_INSTALL_MODULE_DIR="${CMAKE_INSTALL_PREFIX}/${SHL_INSTALL_MODULE_DIR}"
  SHL_MODULE_DIR_FROM_BINDIR="${shl_module_from_bindir}")
