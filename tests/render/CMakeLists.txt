vklabel_add_test(vklabel_render_tests
  SOURCES label_renderer_test.cpp raster_clusters_test.cpp shaded_renderer_test.cpp golden_test.cpp
  LIBS vklabel::render)
target_compile_definitions(vklabel_render_tests PRIVATE VKLABEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(vklabel_render_tests PRIVATE vklabel::io vklabel::mesh)

# The label job: frame ranges, resume and bad input (GPU), and `vklabel render` as a user runs it.
vklabel_add_test(vklabel_render_job_tests
  SOURCES label_job_test.cpp
  LIBS vklabel::render vklabel::export vklabel::synth vklabel::io vklabel::scene nlohmann_json::nlohmann_json)
vklabel_add_test(vklabel_render_cli_tests NEEDS_CLI
  SOURCES label_job_cli_test.cpp
  LIBS vklabel::render vklabel::synth vklabel::scene nlohmann_json::nlohmann_json)
