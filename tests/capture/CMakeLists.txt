vklabel_add_test(vklabel_capture_tests
  SOURCES frame_mailbox_test.cpp
  LIBS vklabel::capture)
vklabel_add_test(vklabel_capture_replay_tests
  SOURCES log_replay_test.cpp
  LIBS vklabel::capture vklabel::io)
