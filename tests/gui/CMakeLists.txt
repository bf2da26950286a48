# The annotation GUI under Xvfb on lavapipe: a replayed session on a synthetic scene, golden
# screenshots of its views. Needs xvfb-run (Debian: xvfb, xauth).
vklabel_add_test(vklabel_gui_tests
  SOURCES gui_replay_test.cpp view_renderer_test.cpp annotator_test.cpp gizmo_test.cpp
  LIBS vklabel::gui_core vklabel::synth vklabel::io nlohmann_json::nlohmann_json)
add_dependencies(vklabel_gui_tests vklabel-annotate)
target_compile_definitions(vklabel_gui_tests PRIVATE
  VKLABEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VKLABEL_ANNOTATE_BINARY="$<TARGET_FILE:vklabel-annotate>")
