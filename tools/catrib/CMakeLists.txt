shl_add_tool(catrib SOURCES catrib.cpp DEPS shl_ri)
