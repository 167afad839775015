# The Reyes renderer: analytic images through the library, and shrender as
# a user runs it.
shl_add_unit_test(reyes SOURCES render_test.cpp shrender_test.cpp DEPS shl_reyes shl_imageio)
add_dependencies(reyes_test shrender)
shl_add_unit_test(reyes_subdiv SOURCES subdiv_test.cpp DEPS shl_reyes shl_imageio ${SHL_OPENSUBDIV_LIBRARY})
shl_add_unit_test(reyes_points_curves SOURCES points_curves_test.cpp DEPS shl_reyes shl_imageio)
