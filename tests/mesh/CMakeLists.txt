# mesh tests: every loader format, real YCB meshes, the PLY writer, geometry, sampling, the object library.
vklabel_add_test(vklabel_mesh_tests
  SOURCES test_mesh_io.cpp test_geometry.cpp test_object_library.cpp
  LIBS vklabel::mesh vklabel::io nlohmann_json::nlohmann_json)
