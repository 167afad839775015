shl_add_unit_test(raytrace SOURCES raytrace_test.cpp DEPS shl_raytrace)
