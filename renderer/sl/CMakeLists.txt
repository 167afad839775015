shl_add_library(sl
  SOURCES lexer.cpp parser.cpp compiler.cpp slx.cpp vm.cpp builtins.cpp builtins_math.cpp message.cpp rx.cpp
  PUBLIC_DEPS shl_util
  PRIVATE_DEPS shl_shadeophost)
# rx.h's services (rx.cpp) must be visible to dlopened plugins: executables
# linking the VM export exactly these symbols.
target_link_options(shl_sl INTERFACE
  "$<BUILD_INTERFACE:-Wl,--dynamic-list=${CMAKE_CURRENT_SOURCE_DIR}/rx.list>")
