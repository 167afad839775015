shl_add_tool(meshrefine SOURCES meshrefine.cpp DEPS shl_raytrace)
