shl_add_tool(shrelight SOURCES shrelight.cpp DEPS shl_pipeline)
