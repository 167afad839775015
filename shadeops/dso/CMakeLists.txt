# shadeop_sh.so: the SH shadeops as a loadable plugin exporting both the
# iterator table (RslPublicFunctions) and classic tables (<name>_shadeops).
# The shlight libraries are linked in statically with their symbols hidden,
# so the plugin carries no undefined shlight symbols and cannot clash with
# the copies inside the renderer that loads it.
add_library(shadeop_sh MODULE shadeop_sh.cpp shadeop_sh_classic.cpp shcore.cpp)
# --- gather3: shProject's batch, vectorised (see shproject.cpp)
target_sources(shadeop_sh PRIVATE shproject.cpp)
# -ffp-contract=off: the accumulating call (gather5) sums w*r into zeroed
# terms and adds them after, which is the per-sample c += w*r to the bit
# only while no multiply-add is fused (FMA targets would fuse it).
set_source_files_properties(shproject.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
target_link_libraries(shadeop_sh PRIVATE shl_shadeopapi shl_sh shl_ptc shl_util)
target_include_directories(shadeop_sh PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(shadeop_sh PRIVATE ${SHL_WARNINGS})
set_target_properties(shadeop_sh PROPERTIES
  PREFIX ""
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  # Beside the compiled shaders, i.e. on the default shader search path.
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/shaders)
target_link_options(shadeop_sh PRIVATE
  -Wl,--exclude-libs,ALL -Wl,--as-needed -Wl,-Bsymbolic -Wl,--no-undefined)
install(TARGETS shadeop_sh LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/shlight/shaders)
