shl_add_unit_test(sh
  SOURCES basis_test.cpp sampling_test.cpp projection_test.cpp rotation_test.cpp
          irradiance_test.cpp envmap_test.cpp
  DEPS shl_sh shl_imageio)
