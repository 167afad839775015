shl_add_library(ri
  SOURCES params.cpp requests.cpp source.cpp lexer.cpp parser.cpp frontend.cpp writer.cpp ri.cpp
  PUBLIC_DEPS shl_util
  PRIVATE_DEPS ZLIB::ZLIB)
