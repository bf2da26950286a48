# eval tests: trajectory file formats, association, alignment, metrics against evo, the CLI, map accuracy.
vklabel_add_test(test_trajectory_io SOURCES test_trajectory_io.cpp LIBS vklabel::io)
vklabel_add_test(test_eval_math SOURCES test_association.cpp test_alignment.cpp LIBS vklabel::eval)
vklabel_add_test(test_eval_evo SOURCES test_metrics_evo.cpp LIBS vklabel::eval)
vklabel_add_test(test_map_metrics SOURCES test_map_metrics.cpp LIBS vklabel::eval)
vklabel_add_test(test_eval_cli NEEDS_CLI SOURCES test_eval_cli.cpp LIBS vklabel::io)
vklabel_add_test(vklabel_eval_pose_tests SOURCES pose_errors_test.cpp label_metrics_test.cpp LIBS vklabel::eval)
