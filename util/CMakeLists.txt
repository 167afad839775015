shl_add_library(util
  SOURCES error.cpp progress.cpp parallel.cpp atomicfile.cpp filecheck.cpp bytesource.cpp
  PUBLIC_DEPS TBB::tbb glm::glm
  PRIVATE_DEPS ZLIB::ZLIB)

# The one image I/O boundary: OpenImageIO / OpenEXR appear only in the image
# module, a shared object that shl_imageio loads on first use
# (util/imagemodule.h), so tools that touch no image do not pay for
# OpenImageIO's ~260 shared libraries at start-up.
set(SHL_IMAGE_MODULE_DIR ${PROJECT_BINARY_DIR}/lib)
set(SHL_INSTALL_MODULE_DIR ${CMAKE_INSTALL_LIBDIR}/shlight)
add_library(shl_oiio_module MODULE imageio.cpp texture.cpp maketexture.cpp cubedescription.cpp imagemodule_entry.cpp)
target_include_directories(shl_oiio_module PRIVATE ${PROJECT_SOURCE_DIR})
# Its copy of shl_util stays hidden (--exclude-libs), as does everything of
# its own but the entry point, and its references bind to its own
# definitions: it never interposes on the host's shl code, nor the host on it.
target_link_libraries(shl_oiio_module PRIVATE shl_util OpenImageIO::OpenImageIO)
target_link_options(shl_oiio_module PRIVATE -Wl,--exclude-libs,ALL -Wl,-Bsymbolic)
# In the sanitizer (fuzz) build the sanitizers' runtime lives in the
# executable that loads the module, so the module has undefined symbols.
if(NOT SHL_FUZZ)
  target_link_options(shl_oiio_module PRIVATE -Wl,--no-undefined)
endif()
target_compile_options(shl_oiio_module PRIVATE ${SHL_WARNINGS})
set_target_properties(shl_oiio_module PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${SHL_IMAGE_MODULE_DIR})
install(TARGETS shl_oiio_module LIBRARY DESTINATION ${SHL_INSTALL_MODULE_DIR})

shl_add_library(imageio
  SOURCES imagemodule.cpp colormap.cpp cubedescription.cpp
  PUBLIC_DEPS shl_util
  PRIVATE_DEPS ${CMAKE_DL_LIBS})
add_dependencies(shl_imageio shl_oiio_module)
file(REAL_PATH ${PROJECT_BINARY_DIR} shl_real_binary_dir)
file(RELATIVE_PATH shl_module_from_bindir ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${SHL_INSTALL_MODULE_DIR})
target_compile_definitions(shl_imageio PRIVATE
  SHL_IMAGE_MODULE_NAME="$<TARGET_FILE_NAME:shl_oiio_module>"
  SHL_BUILD_DIR="${shl_real_binary_dir}"
  SHL_BUILD_MODULE_DIR="${SHL_IMAGE_MODULE_DIR}"
  SHL_INSTALL_MODULE_DIR="${CMAKE_INSTALL_PREFIX}/${SHL_INSTALL_MODULE_DIR}"
  SHL_MODULE_DIR_FROM_BINDIR="${shl_module_from_bindir}")
