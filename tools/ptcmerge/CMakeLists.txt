shl_add_tool(ptcmerge SOURCES ptcmerge.cpp DEPS shl_ptc)
