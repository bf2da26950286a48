vklabel_add_test(vklabel_render_tests
  SOURCES label_renderer_test.cpp raster_clusters_test.cpp shaded_renderer_test.cpp golden_test.cpp
  LIBS vklabel::render)
target_compile_definitions(vklabel_render_tests PRIVATE VKLABEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(vklabel_render_tests PRIVATE vklabel::io vklabel::mesh)
