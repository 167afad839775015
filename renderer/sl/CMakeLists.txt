shl_add_library(sl
  SOURCES lexer.cpp parser.cpp compiler.cpp slx.cpp vm.cpp builtins.cpp builtins_math.cpp
          services.cpp texturing.cpp bake3d.cpp shaderlibrary.cpp
  PUBLIC_DEPS shl_util shl_ptc
  PRIVATE_DEPS shl_shadeophost shl_imageio shl_brickmap)
