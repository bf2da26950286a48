# io tests: readers and writers on the real data (../shared/data), trajectory files, bad input; the CLI.
vklabel_add_test(vklabel_io_tests
  SOURCES image_io_test.cpp camera_file_test.cpp sources_test.cpp klg_test.cpp frame_prefetcher_test.cpp
          trajectory_io_test.cpp ply_test.cpp yaml_file_test.cpp sequence_view_test.cpp generation_test.cpp
  LIBS vklabel::io ZLIB::ZLIB)
vklabel_add_test(vklabel_io_cli_tests NEEDS_CLI SOURCES cli_test.cpp LIBS vklabel::io)
