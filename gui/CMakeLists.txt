# The annotation GUI, vklabel-annotate (docs/gui.md). The core never depends on gui/.
# vklabel_gui_core is headless (offscreen views, the annotation workflow, event replay parsing)
# and is what the tests drive; the executable adds the GLFW window, swapchain and Dear ImGui.
find_package(glfw3 QUIET)
if(NOT glfw3_FOUND)
  message(FATAL_ERROR "vklabel-annotate needs GLFW: install the Debian package 'libglfw3-dev'")
endif()
pkg_check_modules(IMGUI IMPORTED_TARGET imgui)
if(NOT IMGUI_FOUND)
  message(FATAL_ERROR "vklabel-annotate needs Dear ImGui: install the Debian package 'libimgui-dev'")
endif()

add_library(vklabel_gui_core STATIC
  view_renderer.cpp
  gizmo.cpp
  orbit_camera.cpp
  document.cpp
  tools.cpp
  views.cpp
  label_review.cpp
  annotator.cpp
  replay.cpp
)
target_link_libraries(vklabel_gui_core
  PUBLIC vklabel::gpu vklabel::align vklabel::mesh vklabel::scene vklabel::render vklabel::io
  PRIVATE vklabel::warnings)
vklabel_add_shaders(
  TARGET vklabel_gui_core
  NAMESPACE vklabel::gui::shaders
  HEADER gui/shaders.h
  SHADERS
    shaders/view_line.frag
    shaders/view_line.vert
    shaders/view_marker.frag
    shaders/view_marker.vert
    shaders/view_mesh.frag
    shaders/view_mesh.vert
    shaders/view_resolve.frag
    shaders/view_resolve.vert
    shaders/view_splat.comp
)
add_library(vklabel::gui_core ALIAS vklabel_gui_core)

# The desktop window both GUIs run on (GLFW, a swapchain or an X11 copy, Dear ImGui), and the scan window of
# `vklabel scan`, which observes the fuse job running on its own thread.
find_package(X11)
if(NOT X11_FOUND)
  message(FATAL_ERROR "the window's copy presenter needs Xlib: install the Debian package 'libx11-dev'")
endif()
add_library(vklabel_gui_window STATIC
  window_host.cpp presenter.cpp swapchain.cpp x11_copy.cpp frame_image.cpp scan_window.cpp)
target_link_libraries(vklabel_gui_window
  PUBLIC vklabel_gui_core vklabel::fusion vklabel::capture glfw PkgConfig::IMGUI
  PRIVATE vklabel::warnings X11::X11)
add_library(vklabel::gui_window ALIAS vklabel_gui_window)

add_executable(vklabel-annotate main.cpp window.cpp panel.cpp)
target_link_libraries(vklabel-annotate PRIVATE vklabel::warnings vklabel_gui_window CLI11::CLI11)
set_target_properties(vklabel-annotate PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
