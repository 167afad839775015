shl_add_tool(shbake SOURCES shbake.cpp DEPS shl_pipeline)
