shl_add_tool(shrender SOURCES shrender.cpp DEPS shl_reyes)
# Where the standard shaders are: compiled beside the build (the `shaders`
# target), installed, or the sources in the tree (compiled in memory).
target_compile_definitions(shrender PRIVATE
  SHL_BUILD_SHADER_DIR="${PROJECT_BINARY_DIR}/shaders"
  SHL_SOURCE_SHADER_DIR="${PROJECT_SOURCE_DIR}/shaders"
  SHL_INSTALL_SHADER_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/shlight/shaders"
  SHL_INSTALL_SHADER_SOURCE_DIR="${CMAKE_INSTALL_FULL_DATADIR}/shlight/shaders")
target_link_options(shrender PRIVATE "LINKER:--export-dynamic-symbol=Ri*" "LINKER:--export-dynamic-symbol=RI_*")  # lazyproc: for DSO procedurals
