shl_add_library(sh
  SOURCES basis.cpp basis_batch.cpp sampling.cpp projection.cpp envmap.cpp rotation.cpp
          irradiance.cpp
  PUBLIC_DEPS shl_util shl_imageio)
# The batched kernel relies on -O3 loop vectorisation (see basis_batch.cpp).
set_source_files_properties(basis_batch.cpp PROPERTIES COMPILE_OPTIONS "-O3;-ffp-contract=fast")
