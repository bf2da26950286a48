add_executable(vklabel
  main.cpp
  cmd_devices.cpp
  cmd_bench.cpp
  cmd_info.cpp
  cmd_convert.cpp
  log_options.cpp
  cmd_eval.cpp
  cmd_synth.cpp
  cmd_render.cpp
  bench_render.cpp
  peer.cpp
  cmd_fuse.cpp
  fuse_options.cpp
  bench/bench_fuse.cpp
  bench/bench_loop.cpp
  cmd_align.cpp
  bench_icp.cpp
)
target_link_libraries(vklabel PRIVATE vklabel::warnings vklabel::gpu vklabel::kernels vklabel::io vklabel::eval vklabel::synth vklabel::export nlohmann_json::nlohmann_json vklabel::fusion vklabel::fusion_reference vklabel::scene vklabel::align vklabel::mesh CLI11::CLI11)
set_target_properties(vklabel PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
