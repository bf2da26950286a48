# GPU tests: lavapipe in CI, validation layer on, any validation message fails the test.
vklabel_add_test(vklabel_gpu_tests
  SOURCES runtime_test.cpp timing_test.cpp kernels_test.cpp
  LIBS vklabel::kernels)
