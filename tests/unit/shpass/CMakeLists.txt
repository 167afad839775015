# shpass on a tiny scene with the real tools: the SH passes against shbake /
# shrelight on the same points, the final and baseline images against closed
# forms, make-like staleness, interruption, bad pass files.
shl_add_unit_test(shpass SOURCES shpass_test.cpp DEPS shl_ptc shl_imageio)
add_dependencies(shpass_test shpass shrender brickmake shbake shrelight shaders)
