shl_add_tool(shref SOURCES shref.cpp envsampler.cpp DEPS shl_raytrace shl_ptc shl_pipeline shl_imageio)
