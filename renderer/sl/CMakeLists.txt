shl_add_library(sl
  SOURCES lexer.cpp parser.cpp
  PUBLIC_DEPS shl_util)
