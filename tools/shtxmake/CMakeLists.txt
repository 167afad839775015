shl_add_tool(shtxmake SOURCES shtxmake.cpp DEPS shl_imageio)
