shl_add_library(reyes
  SOURCES options.cpp filter.cpp grid.cpp primitive.cpp quadric.cpp polygon.cpp shading.cpp gridcache.cpp hider.cpp
          display.cpp renderer.cpp
          object.cpp procedural.cpp
  PUBLIC_DEPS shl_ri shl_sl shl_util
  PRIVATE_DEPS shl_imageio)
