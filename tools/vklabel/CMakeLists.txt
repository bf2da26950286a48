# Option parsing shared by the commands and the benchmarks.
add_library(vklabel_cli_options STATIC log_options.cpp fuse_options.cpp mesh_object.cpp scene_library.cpp tsdf_options.cpp)
target_link_libraries(vklabel_cli_options
  PUBLIC CLI11::CLI11 vklabel::fusion vklabel::io vklabel::mesh vklabel::scene vklabel::tsdf
  PRIVATE vklabel::warnings vklabel::align)

add_subdirectory(bench)

add_executable(vklabel
  main.cpp
  cmd_devices.cpp
  cmd_bench.cpp
  cmd_info.cpp
  cmd_convert.cpp
  cmd_eval.cpp
  cmd_eval_scores.cpp
  cmd_synth.cpp
  cmd_render.cpp
  cmd_fuse.cpp
  cmd_scan.cpp
  cmd_align.cpp
  cmd_library.cpp
  cmd_record.cpp
  cmd_mesh.cpp
  cmd_dataset.cpp
  cmd_batch.cpp
  cmd_stats.cpp
)
target_link_libraries(vklabel PRIVATE vklabel::capture vklabel::tsdf)
target_link_libraries(vklabel PRIVATE vklabel::warnings vklabel_cli_options vklabel_bench vklabel::gpu vklabel::kernels vklabel::io vklabel::eval vklabel::eval_scene vklabel::render vklabel::synth vklabel::export nlohmann_json::nlohmann_json vklabel::fusion vklabel::scene vklabel::align vklabel::mesh vklabel::dataset vklabel::batch CLI11::CLI11)
set_target_properties(vklabel PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(vklabel PRIVATE vklabel::capture vklabel_gui_window)
