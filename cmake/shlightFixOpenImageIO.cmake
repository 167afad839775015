# Debian 12's OpenImageIO package config names /usr/include/opencv4 as an
# include directory even when OpenCV's headers are not installed, which makes
# CMake refuse every target linking OpenImageIO. Drop include directories
# that do not exist. Used by shlight's build and by its installed package.
if(TARGET OpenImageIO::OpenImageIO)
  get_target_property(_shl_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
  if(_shl_oiio_inc)
    set(_shl_oiio_kept)
    foreach(_shl_dir IN LISTS _shl_oiio_inc)
      if(EXISTS "${_shl_dir}")
        list(APPEND _shl_oiio_kept "${_shl_dir}")
      endif()
    endforeach()
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${_shl_oiio_kept}")
  endif()
endif()
