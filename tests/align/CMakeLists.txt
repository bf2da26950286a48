# Alignment tests: unit tests, synthetic scenes with exact ground truth (generated on the GPU),
# the real YCB-Video frame, the CLI.
vklabel_add_test(vklabel_align_unit_tests
  SOURCES align_unit_test.cpp cloud_test.cpp
  LIBS vklabel::align vklabel::mesh vklabel::scene vklabel::io)
# The colour fit: silhouettes against a reference, the fit on synthetic views.
vklabel_add_test(vklabel_align_color_tests
  SOURCES color_fit_test.cpp
  LIBS vklabel::align vklabel::mesh vklabel::synth)
vklabel_add_test(vklabel_align_real_tests
  SOURCES real_data_test.cpp
  LIBS vklabel::align vklabel::mesh vklabel::io vklabel::eval nlohmann_json::nlohmann_json)
vklabel_add_test(vklabel_align_synth_tests NEEDS_CLI
  SOURCES synth_align_test.cpp
  LIBS vklabel::align vklabel::synth vklabel::mesh vklabel::scene vklabel::io vklabel::eval nlohmann_json::nlohmann_json)
vklabel_add_test(vklabel_align_render_tests
  SOURCES label_render_real_test.cpp
  LIBS vklabel::align vklabel::render vklabel::mesh vklabel::io vklabel::eval nlohmann_json::nlohmann_json)
vklabel_add_test(vklabel_align_pick_tests NEEDS_CLI
  SOURCES pick_test.cpp
  LIBS vklabel::align vklabel::scene vklabel::io)
# A scene mesh (vklabel mesh) as the scene cloud.
vklabel_add_test(vklabel_align_mesh_cloud_tests
  SOURCES mesh_cloud_test.cpp
  LIBS vklabel::align vklabel::mesh vklabel::scene vklabel::synth)
vklabel_add_test(vklabel_align_e2e_tests NEEDS_CLI
  SOURCES e2e_synth_test.cpp
  LIBS vklabel::align vklabel::synth vklabel::eval vklabel::eval_scene vklabel::scene vklabel::io vklabel::gpu)
vklabel_add_test(vklabel_align_one_click_tests NEEDS_CLI
  SOURCES one_click_test.cpp
  LIBS vklabel::align vklabel::synth vklabel::eval vklabel::mesh vklabel::scene vklabel::io vklabel::gpu)
# The README's "typical scene" block, read from README.md and run verbatim on the 7-Scenes kitchen.
vklabel_add_test(vklabel_align_readme_tests NEEDS_CLI
  SOURCES readme_typical_scene_test.cpp
  LIBS vklabel::scene nlohmann_json::nlohmann_json)
target_compile_definitions(vklabel_align_readme_tests PRIVATE VKLABEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
