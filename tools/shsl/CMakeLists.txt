shl_add_tool(shsl SOURCES shsl.cpp DEPS shl_sl)
