# Every tool that writes files against symlinks, FIFOs, modes and device
# nodes at its output path, and the inputs the tools must refuse.
shl_add_unit_test(toolpaths SOURCES toolpaths_test.cpp DEPS shl_imageio)
add_dependencies(toolpaths_test ptcmerge meshtoptc shbake shrelight brickmake shsl shenv shfit catrib bkmview
  ptcview ptcinfo bkminfo)
