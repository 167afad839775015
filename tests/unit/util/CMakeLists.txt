shl_add_unit_test(util SOURCES util_test.cpp atomicfile_test.cpp filecheck_test.cpp imageio_test.cpp DEPS shl_util shl_imageio)
shl_add_unit_test(imagewrite SOURCES imagewrite_test.cpp DEPS shl_util shl_imageio)
shl_add_unit_test(nativetexture SOURCES nativetexture_test.cpp DEPS shl_util shl_imageio)
