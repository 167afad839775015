shl_add_library(sl
  SOURCES lexer.cpp parser.cpp compiler.cpp slx.cpp vm.cpp builtins.cpp builtins_math.cpp message.cpp
  PUBLIC_DEPS shl_util
  PRIVATE_DEPS shl_shadeophost)
