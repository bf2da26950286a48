# The GPU layer's tests: lavapipe in CI, validation layer on, any validation message fails the
# test. The timing test dispatches a kernel with variants (stream compaction), hence the kernels
# and their references.
vklabel_add_test(vklabel_gpu_tests
  SOURCES runtime_test.cpp timing_test.cpp
  LIBS vklabel::kernels vklabel::kernels_reference)
