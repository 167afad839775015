shl_add_unit_test(raytrace SOURCES raytrace_test.cpp DEPS shl_raytrace)
shl_add_unit_test(meshrefine SOURCES meshrefine_test.cpp DEPS shl_raytrace)
add_dependencies(meshrefine_test meshrefine)
shl_add_unit_test(raytrace_motion SOURCES motion_test.cpp DEPS shl_raytrace)
