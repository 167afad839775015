# The Reyes renderer: analytic images through the library, and shrender as
# a user runs it.
shl_add_unit_test(reyes SOURCES render_test.cpp shrender_test.cpp DEPS shl_reyes shl_imageio)
add_dependencies(reyes_test shrender)
shl_add_unit_test(reyes_compat SOURCES compat_test.cpp DEPS shl_reyes shl_imageio)
