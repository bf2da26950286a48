# eval tests: association, Umeyama alignment, trajectory metrics against evo, map accuracy, pose
# errors and label scores by hand, label image files; scene poses (GPU); the CLI.
vklabel_add_test(vklabel_eval_tests
  SOURCES association_test.cpp umeyama_test.cpp trajectory_metrics_test.cpp map_metrics_test.cpp
          pose_errors_test.cpp label_metrics_test.cpp label_images_test.cpp
          mesh_metrics_test.cpp
  LIBS vklabel::eval)
vklabel_add_test(vklabel_eval_scene_tests
  SOURCES scene_poses_test.cpp
  LIBS vklabel::eval_scene vklabel::render vklabel::export vklabel::synth vklabel::io vklabel::mesh vklabel::scene
       nlohmann_json::nlohmann_json)
vklabel_add_test(vklabel_eval_cli_tests NEEDS_CLI SOURCES eval_cli_test.cpp LIBS vklabel::io)
