vklabel_add_test(vklabel_fusion_tests
  SOURCES fusion_test.cpp tracking_test.cpp trajectory_regression_test.cpp
  LIBS vklabel::fusion vklabel::fusion_reference vklabel::render vklabel::synth vklabel::io vklabel::eval)
target_compile_definitions(vklabel_fusion_tests PRIVATE VKLABEL_FUSION_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/data")
vklabel_add_test(vklabel_fusion_parity_tests
  SOURCES predict_parity_test.cpp fuse_parity_test.cpp
  LIBS vklabel::fusion vklabel::fusion_reference vklabel::render vklabel::synth vklabel::kernels_reference)

vklabel_add_test(vklabel_fusion_loop_tests
  SOURCES loop/deformation_test.cpp loop/graph_reference.cpp loop/graph_sampler_test.cpp loop/graph_solver_test.cpp
          loop/loop_closure_test.cpp
          loop/real_loop_test.cpp
  LIBS vklabel::fusion vklabel::render vklabel::synth vklabel::eval vklabel::io vklabel_bench)

# The judgments of `vklabel bench loop --sequence` (tools/vklabel/bench), on hand-made runs.
vklabel_add_test(vklabel_fusion_loop_bench_tests
  SOURCES loop/loop_sequences_test.cpp
  LIBS vklabel_bench vklabel::fusion vklabel::eval)

vklabel_add_test(vklabel_fusion_cli_tests NEEDS_CLI
  SOURCES fuse_cli_test.cpp
  LIBS vklabel::io)

vklabel_add_test(vklabel_fusion_job_tests NEEDS_CLI
  SOURCES fuse_job_test.cpp fuse_output_test.cpp
  LIBS vklabel::fusion vklabel::io vklabel::scene)

vklabel_add_test(vklabel_fusion_scan_tests NEEDS_CLI
  SOURCES scan_test.cpp
  LIBS vklabel::fusion vklabel::capture vklabel::io)

vklabel_add_test(vklabel_fusion_refine_tests
  SOURCES refine_poses_test.cpp
  LIBS vklabel::fusion vklabel::render vklabel::synth vklabel::io)
