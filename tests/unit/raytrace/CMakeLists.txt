shl_add_unit_test(raytrace SOURCES raytrace_test.cpp DEPS shl_raytrace)
shl_add_unit_test(raytrace_motion SOURCES motion_test.cpp DEPS shl_raytrace)
