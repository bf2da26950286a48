# eval tests: association, Umeyama alignment, trajectory metrics against evo, map accuracy, pose
# errors and label scores by hand; the CLI.
vklabel_add_test(vklabel_eval_tests
  SOURCES association_test.cpp umeyama_test.cpp trajectory_metrics_test.cpp map_metrics_test.cpp
          pose_errors_test.cpp label_metrics_test.cpp
  LIBS vklabel::eval)
vklabel_add_test(vklabel_eval_cli_tests NEEDS_CLI SOURCES eval_cli_test.cpp LIBS vklabel::io)
