# Meshes (OBJ/PLY/STL/VTP), the object library (object_data.yaml) and surface sampling.
add_library(vklabel_mesh STATIC
  mesh_io.cpp
  obj.cpp
  stl.cpp
  vtp.cpp
  geometry.cpp
  sampling.cpp
  object_library.cpp
)
target_link_libraries(vklabel_mesh
  PUBLIC vklabel::types
  PRIVATE vklabel::warnings vklabel::io yaml-cpp::yaml-cpp ZLIB::ZLIB)
add_library(vklabel::mesh ALIAS vklabel_mesh)
