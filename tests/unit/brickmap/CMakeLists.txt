shl_add_unit_test(brickmap SOURCES brickmap_test.cpp bkmfile_test.cpp ptcinput_test.cpp tools_test.cpp DEPS shl_brickmap shl_ptc)
# The tools test runs the command-line tools.
add_dependencies(brickmap_test brickmake bkminfo bkmview)
