# Wall geometry: triangle meshes (3D) and polylines (2D), their import, closest-point and crossing
# queries, and inside tests for seeding. Embree and assimp stay behind this folder's .cpp files.
add_library(slosh_geometry
  isolate.cpp
  mesh.cpp
  mesh_import.cpp
  mesh_check.cpp
  wall_index.cpp
  winding_number.cpp
)
target_link_libraries(slosh_geometry
  PUBLIC slosh_core Eigen3::Eigen
  PRIVATE embree assimp::assimp)
