shl_add_tool(brickmake SOURCES brickmake.cpp DEPS shl_brickmap)
