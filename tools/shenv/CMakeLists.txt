shl_add_tool(shenv SOURCES shenv.cpp DEPS shl_sh shl_imageio)
