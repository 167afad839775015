shl_add_tool(bkminfo SOURCES bkminfo.cpp DEPS shl_brickmap)
