# The kernels' CPU references against their GPU versions (lavapipe in CI, validation on).
vklabel_add_test(vklabel_kernels_tests
  SOURCES depth_kernels_test.cpp reduction_test.cpp
  LIBS vklabel::kernels vklabel::kernels_reference)
