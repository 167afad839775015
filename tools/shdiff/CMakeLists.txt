shl_add_tool(shdiff SOURCES shdiff.cpp DEPS shl_imageio)
