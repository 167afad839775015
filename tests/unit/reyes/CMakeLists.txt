# The Reyes renderer: analytic images through the library, and shrender as
# a user runs it.
shl_add_unit_test(reyes SOURCES render_test.cpp shrender_test.cpp DEPS shl_reyes shl_imageio)
add_dependencies(reyes_test shrender)
shl_add_unit_test(reyes_geom SOURCES geom_test.cpp DEPS shl_reyes shl_imageio)
# shade: displacement, atmosphere, imager, matte, attribute()/option(), spaces, lights, DSO shadeops
shl_add_unit_test(reyes_shade SOURCES shade_test.cpp DEPS shl_reyes shl_imageio)
target_compile_definitions(reyes_shade_test PRIVATE SHL_DSO_DIR="$<TARGET_FILE_DIR:shadeop_sh>")
add_dependencies(reyes_shade_test shadeop_sh)
shl_add_unit_test(reyes_cli SOURCES cli_test.cpp DEPS shl_reyes shl_imageio)
add_dependencies(reyes_cli_test shrender)
shl_add_unit_test(reyes_texture SOURCES texture_test.cpp DEPS shl_reyes shl_imageio)
shl_add_unit_test(reyes_hider SOURCES hider_test.cpp DEPS shl_reyes shl_imageio)
shl_add_unit_test(reyes_subdiv SOURCES subdiv_test.cpp DEPS shl_reyes shl_imageio ${SHL_OPENSUBDIV_LIBRARY})
shl_add_unit_test(reyes_points_curves SOURCES points_curves_test.cpp DEPS shl_reyes shl_imageio)
shl_add_unit_test(reyes_compat SOURCES compat_test.cpp DEPS shl_reyes shl_imageio)
# ray: ray tracing in shrender (occlusion, gather)
shl_add_unit_test(reyes_ray SOURCES ray_test.cpp DEPS shl_reyes shl_imageio shl_ptc)
target_compile_definitions(reyes_ray_test PRIVATE SHL_DSO_DIR="$<TARGET_FILE_DIR:shadeop_sh>")
add_dependencies(reyes_ray_test shadeop_sh)
# perf: the thesis' listing 2.1 rendered by shrender (tests/data/thesis)
shl_add_unit_test(reyes_thesis SOURCES thesis_test.cpp DEPS shl_reyes shl_imageio)
add_dependencies(reyes_thesis_test shrender)
# pointbased: the bake/occlusion RIB pair of tests/data/pointbased through shrender
shl_add_unit_test(reyes_pointbased SOURCES pointbased_test.cpp DEPS shl_reyes shl_imageio shl_ptc)
add_dependencies(reyes_pointbased_test shrender)
# trace: trace(), transmission(), shadow("raytrace"), indirectdiffuse(), gather options
shl_add_unit_test(reyes_trace SOURCES trace_test.cpp DEPS shl_reyes shl_imageio)
# features: Perspective, Attribute "cull", Blobby, DisplayChannel parameters, texture statistics
shl_add_unit_test(reyes_features SOURCES features_test.cpp DEPS shl_reyes shl_imageio shl_ptc)
# mesh: polygon meshes as one primitive of face ranges
shl_add_unit_test(reyes_mesh SOURCES mesh_test.cpp DEPS shl_reyes shl_imageio)
shl_add_unit_test(reyes_area SOURCES area_test.cpp DEPS shl_reyes shl_imageio)
shl_add_unit_test(reyes_visinst SOURCES visinst_test.cpp DEPS shl_reyes shl_imageio)
shl_add_unit_test(reyes_writers SOURCES writers_test.cpp DEPS shl_reyes shl_imageio)
# reyesspeed: the hider's primitive flow (split once per frame, dice rates per piece)
shl_add_unit_test(reyes_reyesspeed SOURCES reyesspeed_test.cpp DEPS shl_reyes shl_imageio)
# lazyproc: procedurals run when their bound reaches a bucket, DSO procedurals
# (a test DSO whose Ri* calls the test program exports to it)
add_library(lazyproc_dso MODULE lazyproc_dso.cpp)
target_include_directories(lazyproc_dso PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(lazyproc_dso PROPERTIES PREFIX "")
shl_add_unit_test(reyes_lazyproc SOURCES lazyproc_test.cpp DEPS shl_reyes shl_imageio ${CMAKE_DL_LIBS})
target_link_options(reyes_lazyproc_test PRIVATE "LINKER:--export-dynamic-symbol=Ri*" "LINKER:--export-dynamic-symbol=RI_*")
target_compile_definitions(reyes_lazyproc_test PRIVATE SHL_LAZYPROC_DSO="$<TARGET_FILE:lazyproc_dso>")
add_dependencies(reyes_lazyproc_test lazyproc_dso)
shl_add_unit_test(reyes_mblur SOURCES mblur_test.cpp DEPS shl_reyes shl_imageio)
shl_add_unit_test(reyes_dicerate SOURCES dicerate_test.cpp DEPS shl_reyes shl_imageio)
# occlmap: occlusion maps (Display "shadow" "append", occlusion("map", ...)) and Quantize for output variables
shl_add_unit_test(reyes_occlmap SOURCES occlmap_test.cpp DEPS shl_reyes shl_imageio)
add_dependencies(reyes_occlmap_test shrender)
shl_add_unit_test(reyes_mblur2 SOURCES stitchmotion_test.cpp blurrate_test.cpp DEPS shl_reyes shl_imageio)
shl_add_unit_test(reyes_tracespace SOURCES tracespace_test.cpp DEPS shl_reyes shl_imageio)  # --- gather4
# raykinds: ray kinds of Attribute "visibility", transmission through shaders' Oi, gather categories, hit s/t/u/v, "trace" "bias"
shl_add_unit_test(reyes_raykinds SOURCES raykinds_test.cpp DEPS shl_reyes shl_imageio)
shl_add_unit_test(reyes_quadric SOURCES quadric_test.cpp DEPS shl_reyes)  # --- quadric: separable dicing, filter tables
shl_add_unit_test(reyes_perf21 SOURCES perf21_test.cpp DEPS shl_reyes shl_imageio)  # --- perf21: filter scatter, kept stitch walks
shl_add_unit_test(reyes_perf22 SOURCES perf22_test.cpp DEPS shl_reyes shl_imageio)  # --- perf22: the live region, bucket-size invariance
# meshspeed: small faces of a polygon mesh dice together, one grid of faces
shl_add_unit_test(reyes_meshspeed SOURCES meshspeed_test.cpp DEPS shl_reyes shl_imageio)
# sweep: RIB as Aqsis' examples write it (scripts/compare-aqsis findings)
shl_add_unit_test(reyes_sweep SOURCES sweep_test.cpp DEPS shl_reyes shl_imageio)
shl_add_unit_test(reyes_shpass4 SOURCES patchorder_test.cpp DEPS shl_reyes shl_imageio)  # --- shpass4: mesh patches in spatial order
shl_add_unit_test(reyes_teapot SOURCES teapot_test.cpp DEPS shl_reyes shl_imageio)
shl_add_unit_test(reyes_pbgrid SOURCES pbgrid_test.cpp DEPS shl_reyes shl_imageio)
add_dependencies(reyes_pbgrid_test shrender)
# dof: depth of field's lens regions against a brute-force scan of the samples
shl_add_unit_test(reyes_dof SOURCES dof_test.cpp DEPS shl_reyes shl_imageio)
shl_add_unit_test(reyes_cracks SOURCES cracks_test.cpp DEPS shl_reyes shl_imageio)  # --- cracks: shared patch edges, CSG
shl_add_unit_test(reyes_texspeed SOURCES texspeed_test.cpp DEPS shl_reyes shl_imageio)
# rendersh: null-hider meshes shade their vertices once, bake3d interpolates per face
shl_add_unit_test(reyes_rendersh SOURCES rendersh_test.cpp DEPS shl_reyes shl_imageio shl_ptc)
# relight: light loops over pointwise lights shade a null-hider mesh's vertices once
shl_add_unit_test(reyes_relight SOURCES relight_test.cpp DEPS shl_reyes shl_imageio shl_ptc)
target_compile_definitions(reyes_relight_test PRIVATE SHL_DSO_DIR="$<TARGET_FILE_DIR:shadeop_sh>")
add_dependencies(reyes_relight_test shadeop_sh)
shl_add_unit_test(reyes_lights SOURCES lights_test.cpp DEPS shl_reyes shl_imageio)  # --- lights: the cost of lights
shl_add_unit_test(reyes_texsub SOURCES texsub_test.cpp DEPS shl_reyes shl_imageio ${SHL_OPENSUBDIV_LIBRARY})  # --- texsub: bench-scene speed
# --- blur: depth of field and motion blur speed-ups checked against brute force
shl_add_unit_test(reyes_blur SOURCES blur_test.cpp DEPS shl_reyes shl_imageio)
# --- gather6: gather occlusion streams made in the trace space under a tilted camera
shl_add_unit_test(reyes_gathertrace SOURCES gathertrace_test.cpp DEPS shl_reyes shl_imageio)
