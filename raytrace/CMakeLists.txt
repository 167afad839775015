# raytrace: the only module that includes Embree. Scenes of triangle meshes
# and oriented disks (surfels), batched occlusion and intersection queries,
# mesh files (OBJ through tinyobjloader, PLY through Assimp) and blue-noise surface sampling.
shl_add_library(raytrace
  SOURCES scene.cpp mesh.cpp meshrefine.cpp objcheck.cpp plycheck.cpp surfacesample.cpp sampleelimination.cpp
  PUBLIC_DEPS shl_util
  PRIVATE_DEPS embree tinyobjloader::tinyobjloader assimp::assimp)
