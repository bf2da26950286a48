# mesh tests: every loader format (.vtp in every encoding), real YCB meshes, the PLY writer, geometry, sampling, the object library.
vklabel_add_test(vklabel_mesh_tests
  SOURCES mesh_io_test.cpp geometry_test.cpp object_library_test.cpp library_units_test.cpp vtp_test.cpp
          object_symmetry_test.cpp
  LIBS vklabel::mesh vklabel::io nlohmann_json::nlohmann_json ZLIB::ZLIB)
# `vklabel library`, `fuse --library` and render with a scaled library, run as commands.
vklabel_add_test(vklabel_mesh_cli_tests NEEDS_CLI
  SOURCES library_cli_test.cpp
  LIBS vklabel::mesh vklabel::scene nlohmann_json::nlohmann_json)
# The object cut-out of `vklabel mesh --object` (shapes made in the test, synth's YCB layout, the real
# YCB-Video frame) and the OBJ/PLY writers.
vklabel_add_test(vklabel_mesh_cutout_tests
  SOURCES object_cutout_test.cpp mesh_write_test.cpp object_cutout_synth_test.cpp object_cutout_real_test.cpp
  LIBS vklabel::mesh vklabel::align vklabel::synth)
# The option parsing and run of `vklabel mesh --object` (tools/vklabel/mesh_object.cpp).
vklabel_add_test(vklabel_mesh_object_tests
  SOURCES mesh_object_test.cpp
  LIBS vklabel_cli_options vklabel::mesh vklabel::scene vklabel::align vklabel::synth)
# A scanned object end to end (synth orbit, fuse, mesh, cut-out; 1-click in another scene, labels),
# run as commands; tools/scan_object_check.sh runs it larger.
vklabel_add_test(vklabel_mesh_scan_tests NEEDS_CLI
  SOURCES scan_object_test.cpp
  LIBS vklabel::mesh vklabel::align vklabel::synth vklabel::eval vklabel::scene vklabel::io vklabel::gpu)
