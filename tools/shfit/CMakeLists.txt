shl_add_tool(shfit SOURCES shfit.cpp DEPS shl_shfit shl_imageio)
