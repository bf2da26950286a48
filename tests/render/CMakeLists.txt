vklabel_add_test(vklabel_render_tests
  SOURCES label_renderer_test.cpp shaded_renderer_test.cpp
  LIBS vklabel::render)
