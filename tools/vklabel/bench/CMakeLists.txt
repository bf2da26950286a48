# The benchmarks of `vklabel bench`, and the peers they run beside vklabel (pyrender, Open3D).
add_library(vklabel_bench STATIC
  bench_kernels.cpp
  bench_render.cpp
  bench_icp.cpp
  bench_fuse.cpp
  bench_loop.cpp
  bench_mesh.cpp
  bench_graph.cpp
  loop_sequences.cpp
  peer.cpp
)
target_link_libraries(vklabel_bench
  PUBLIC CLI11::CLI11
  PRIVATE vklabel::warnings vklabel_cli_options vklabel::gpu vklabel::kernels vklabel::fusion vklabel::eval vklabel::scene vklabel::render vklabel::export
          vklabel::synth vklabel::mesh vklabel::align vklabel::io vklabel::tsdf nlohmann_json::nlohmann_json)
