shl_add_library(sl
  SOURCES diagnostics.cpp lexer.cpp parser.cpp compiler.cpp slx.cpp vm.cpp builtins.cpp builtins_math.cpp builtins_spline.cpp message.cpp rx.cpp
          services.cpp texturing.cpp bake3d.cpp shaderlibrary.cpp
          gatherwide.cpp
          lightuse.cpp
          gatherlanes.cpp
  PUBLIC_DEPS shl_util shl_ptc
  PRIVATE_DEPS shl_shadeophost shl_imageio shl_brickmap)
# rx.h's services (rx.cpp) must be visible to dlopened plugins: executables
# linking the VM export exactly these symbols.
target_link_options(shl_sl INTERFACE
  "$<BUILD_INTERFACE:-Wl,--dynamic-list=${CMAKE_CURRENT_SOURCE_DIR}/rx.list>")
# --- gather6: the gather bodies' lane loops, vectorised (see gatherlanes.cpp)
set_source_files_properties(gatherlanes.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math")
