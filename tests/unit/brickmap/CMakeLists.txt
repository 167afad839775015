shl_add_unit_test(brickmap SOURCES brickmap_test.cpp DEPS shl_brickmap)
