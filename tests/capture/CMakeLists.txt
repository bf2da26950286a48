vklabel_add_test(vklabel_capture_tests
  SOURCES frame_mailbox_test.cpp
  LIBS vklabel::capture)
