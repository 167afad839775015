shl_add_tool(ptcinfo SOURCES ptcinfo.cpp DEPS shl_ptc)
