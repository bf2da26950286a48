# io tests: readers and writers on the real data (../shared/data), and bad input.
vklabel_add_test(test_io
  SOURCES image_io_test.cpp camera_file_test.cpp sources_test.cpp klg_test.cpp frame_prefetcher_test.cpp
  LIBS vklabel::io ZLIB::ZLIB)
vklabel_add_test(test_io_cli NEEDS_CLI SOURCES cli_test.cpp LIBS vklabel::io)
