# Meshes (OBJ/PLY/STL/VTP read, OBJ/PLY written), the object library (object_data.yaml), surface
# sampling, simplification and cutting scanned objects out of scene meshes.
add_library(vklabel_mesh STATIC
  mesh_io.cpp
  obj.cpp
  stl.cpp
  vtp.cpp
  geometry.cpp
  sampling.cpp
  object_library.cpp
  object_library_add.cpp
  object_cutout.cpp
  simplify.cpp
  detail/polygon_fill.cpp
  obj_write.cpp
)
target_link_libraries(vklabel_mesh
  PUBLIC vklabel::types
  PRIVATE vklabel::warnings vklabel::io yaml-cpp::yaml-cpp ZLIB::ZLIB meshoptimizer::meshoptimizer)
add_library(vklabel::mesh ALIAS vklabel_mesh)
