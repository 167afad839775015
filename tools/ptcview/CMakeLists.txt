shl_add_tool(ptcview SOURCES ptcview.cpp DEPS shl_ptc shl_imageio)
