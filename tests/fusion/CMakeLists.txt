vklabel_add_test(vklabel_fusion_tests
  SOURCES fusion_test.cpp tracking_test.cpp
  LIBS vklabel::fusion vklabel::render vklabel::synth vklabel::io vklabel::eval)
vklabel_add_test(vklabel_fusion_parity_tests
  SOURCES kernel_parity_test.cpp
  LIBS vklabel::fusion vklabel::render vklabel::synth vklabel::kernels_reference)

vklabel_add_test(vklabel_loop_closure_tests
  SOURCES deformation_test.cpp loop_closure_test.cpp
  LIBS vklabel::fusion vklabel::render vklabel::synth vklabel::eval)

vklabel_add_test(vklabel_fuse_cli_tests NEEDS_CLI
  SOURCES fuse_cli_test.cpp
  LIBS vklabel::io)
