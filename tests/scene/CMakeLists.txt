vklabel_add_test(vklabel_scene_tests
  SOURCES scene_test.cpp
  LIBS vklabel::scene vklabel::io)
