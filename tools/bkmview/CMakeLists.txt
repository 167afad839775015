shl_add_tool(bkmview SOURCES bkmview.cpp DEPS shl_brickmap shl_imageio)
