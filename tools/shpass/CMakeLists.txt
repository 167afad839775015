# shpass: the pass driver (TOML pass descriptions -> RIB per pass -> shrender,
# brickmake), make-like. toml++ is Debian's libtomlplusplus-dev.
find_package(tomlplusplus REQUIRED)
shl_add_tool(shpass SOURCES shpass.cpp passfile.cpp jobs.cpp run.cpp envlight.cpp
  DEPS tomlplusplus::tomlplusplus shl_ri shl_ptc shl_pipeline shl_util)
# It runs these (and the shaders its passes name); building shpass builds them.
add_dependencies(shpass shrender brickmake)
add_dependencies(shpass shaders)
