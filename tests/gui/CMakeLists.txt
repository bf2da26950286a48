# The annotation GUI under Xvfb on lavapipe: a replayed session on a synthetic scene, golden
# screenshots of its views. Needs xvfb-run (Debian: xvfb, xauth).
vklabel_add_test(vklabel_gui_tests
  SOURCES gui_replay_test.cpp view_renderer_test.cpp annotator_test.cpp gizmo_test.cpp
  LIBS vklabel::gui_core vklabel::synth vklabel::io nlohmann_json::nlohmann_json)
add_dependencies(vklabel_gui_tests vklabel-annotate)
target_compile_definitions(vklabel_gui_tests PRIVATE
  VKLABEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VKLABEL_ANNOTATE_BINARY="$<TARGET_FILE:vklabel-annotate>")

# The scan window of `vklabel scan` under Xvfb: a replayed session and a golden screenshot.
vklabel_add_test(vklabel_gui_scan_tests NEEDS_CLI
  SOURCES scan_window_test.cpp
  LIBS vklabel::io vklabel::scene)
add_dependencies(vklabel_gui_scan_tests vklabel-annotate)
target_compile_definitions(vklabel_gui_scan_tests PRIVATE
  VKLABEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VKLABEL_ANNOTATE_BINARY="$<TARGET_FILE:vklabel-annotate>")

# The window's presenters (swapchain, X11 copy) under Xvfb: what the X server shows is the frame.
find_package(X11 REQUIRED)
add_executable(vklabel_present_check present_check.cpp)
target_link_libraries(vklabel_present_check PRIVATE vklabel::warnings vklabel_gui_window vklabel_test_support X11::X11)
vklabel_add_test(vklabel_gui_present_tests SOURCES present_test.cpp)
add_dependencies(vklabel_gui_present_tests vklabel_present_check)
target_compile_definitions(vklabel_gui_present_tests PRIVATE
  VKLABEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VKLABEL_PRESENT_CHECK="$<TARGET_FILE:vklabel_present_check>")
