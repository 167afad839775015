# The SH pipeline tools (meshtoptc, shbake, shrelight): their shared library
# against analytic configurations, and the executables on good and bad input.
shl_add_unit_test(shpipeline SOURCES bake_test.cpp tools_test.cpp dominantlight_test.cpp DEPS shl_shpipeline)
add_dependencies(shpipeline_test meshtoptc shbake shrelight shenv ptcview)
