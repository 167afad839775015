shl_add_library(reyes
  SOURCES options.cpp filter.cpp grid.cpp primitive.cpp quadric.cpp polygon.cpp shading.cpp gridcache.cpp hider.cpp
          display.cpp renderer.cpp
          frames.cpp maketextures.cpp channels.cpp outputvars.cpp motion.cpp
          triangulate.cpp bicubic.cpp teapot.cpp nupatch.cpp
          subdiv.cpp points.cpp curves.cpp
          object.cpp procedural.cpp
  PUBLIC_DEPS shl_ri shl_sl shl_util
  PRIVATE_DEPS shl_imageio
               ${SHL_OPENSUBDIV_LIBRARY})
# shade: displacement, imager, attribute()/option() and the screen spaces, DSO shadeops
target_sources(shl_reyes PRIVATE displacement.cpp imager.cpp query.cpp)
target_link_libraries(shl_reyes PRIVATE shl_shadeophost)
# ray: the frame's ray-tracing scene, occlusion() and gather()
target_sources(shl_reyes PRIVATE raytracing.cpp)
target_link_libraries(shl_reyes PUBLIC shl_raytrace)
# pointbased: occlusion()/indirectdiffuse() with "pointbased" 1 through pointbased/
target_sources(shl_reyes PRIVATE pointocclusion.cpp)
target_link_libraries(shl_reyes PRIVATE shl_pointbased)
# trace: trace(), transmission(), shadow("raytrace"), indirectdiffuse(), hit shading
target_sources(shl_reyes PRIVATE traceshadeops.cpp hitshading.cpp)
# features: culling, Blobby, display channel parameters
target_sources(shl_reyes PRIVATE cull.cpp blobby.cpp)
# mesh: polygon meshes as one primitive of face ranges
target_sources(shl_reyes PRIVATE polygonmesh.cpp)
# rendersh: a null-hider mesh's vertices shaded once each (meshvertices.h)
target_sources(shl_reyes PRIVATE meshvertices.cpp)
# lazyproc: DSO procedurals (Procedural "DynamicLoad")
target_sources(shl_reyes PRIVATE dynamicload.cpp)
target_link_libraries(shl_reyes PRIVATE ${CMAKE_DL_LIBS})
# area: the frame's ray scene (rayscene.cpp), area lights
target_sources(shl_reyes PRIVATE rayscene.cpp arealight.cpp)
target_link_libraries(shl_reyes PRIVATE shl_sh)  # the radical inverse of the samples
target_sources(shl_reyes PRIVATE shaderlayers.cpp)  # --- layers
# visinst: ObjectInstance as Embree instances in the ray scene
target_sources(shl_reyes PRIVATE rayinstances.cpp)
# writers: shader instances reused across the grids of a frame
target_sources(shl_reyes PRIVATE shaderpool.cpp)
# reyesspeed: the frame's bucket layout and raster bounds, its split tree
target_sources(shl_reyes PRIVATE bucketing.cpp splittree.cpp)
# --- gather3: the gather batches' ray directions, vectorised (see raysampling.cpp)
target_sources(shl_reyes PRIVATE raysampling.cpp)
set_source_files_properties(raysampling.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno")
# dicerate: dice rates per piece, shared edges stitched
target_sources(shl_reyes PRIVATE stitch.cpp)
# mblur2: coarser dicing of blurred primitives (GeometricApproximation "motionfactor"/"focusfactor")
target_sources(shl_reyes PRIVATE blurrate.cpp)
# --- gather4: the ray scene built and traced in camera space turned to the world's axes
target_sources(shl_reyes PRIVATE tracespace.cpp)
# --- quadric: the pixel filters' weight tables
target_sources(shl_reyes PRIVATE filtertable.cpp)
# --- sweep: level of detail (Detail, DetailRange, RelativeDetail)
target_sources(shl_reyes PRIVATE levelofdetail.cpp)
# --- shpass4: mesh patches in spatial order (the split tree frees compact pieces early)
target_sources(shl_reyes PRIVATE patchorder.cpp)
# --- dof: depth of field, the samples grouped by lens region
target_sources(shl_reyes PRIVATE lensregions.cpp)
# --- blur: the depth below which a still micropolygon under depth of field hides nothing
target_sources(shl_reyes PRIVATE blurdepth.cpp)
# --- cracks: patch borders stitched to their neighbours'
target_sources(shl_reyes PRIVATE patchedges.cpp)
target_sources(shl_reyes PRIVATE csg.cpp solids.cpp)  # --- cracks: SolidBegin/SolidEnd (CSG)
# --- lights: transmission hits shaded without lights when their Oi cannot use them
target_sources(shl_reyes PRIVATE lightuse.cpp)
