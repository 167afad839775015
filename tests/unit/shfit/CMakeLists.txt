shl_add_unit_test(shfit SOURCES shfit_test.cpp DEPS shl_shfit shl_imageio)
if(TARGET shfit)
  add_dependencies(shfit_test shfit)
endif()
