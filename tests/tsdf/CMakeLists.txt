vklabel_add_test(vklabel_tsdf_tests
  SOURCES mc_table_test.cpp tsdf_parity_test.cpp tsdf_surface_test.cpp
  LIBS vklabel::tsdf vklabel::tsdf_reference vklabel::mesh)

vklabel_add_test(vklabel_tsdf_cli_tests NEEDS_CLI
  SOURCES mesh_cli_test.cpp
  LIBS vklabel::tsdf vklabel::io vklabel::scene vklabel::mesh)
