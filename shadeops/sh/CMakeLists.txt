shl_add_library(sh
  SOURCES basis.cpp basis_batch.cpp sampling.cpp projection.cpp envmap.cpp rotation.cpp
          irradiance.cpp
  PUBLIC_DEPS shl_util shl_imageio)
# The batched kernel relies on -O3 loop vectorisation (see basis_batch.cpp);
# 512-bit vectors (used only by the AVX-512 clone) hold one 16-direction block.
set_source_files_properties(basis_batch.cpp PROPERTIES COMPILE_OPTIONS "-O3;-ffp-contract=fast;-mprefer-vector-width=512")

# Inverse lighting (Ceres) is its own library so that code linking only the
# SH math (the shadeop DSO) does not pull in Ceres.
shl_add_library(shfit
  SOURCES fit.cpp
  PUBLIC_DEPS shl_sh shl_imageio
  PRIVATE_DEPS Ceres::ceres)
