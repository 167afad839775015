shl_add_tool(shfacts SOURCES shfacts.cpp DEPS shl_sh)
