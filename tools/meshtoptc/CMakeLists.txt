shl_add_tool(meshtoptc SOURCES meshtoptc.cpp DEPS shl_pipeline)
