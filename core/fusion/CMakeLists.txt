add_library(vklabel_fusion STATIC
  fusion_config.cpp
  maps.cpp
  detail/fuse_output.cpp
  detail/pipeline_desc.cpp
  preprocess.cpp
  predict.cpp
  track.cpp
  fuse.cpp
  surfel_codec.cpp
  fusion_engine.cpp
  fuse_job.cpp
  refine_poses.cpp
  loop/deformation_graph.cpp
  loop/ferns.cpp
  loop/graph_sampler.cpp
  loop/graph_solver.cpp
  loop/loop_closure.cpp
)
target_link_libraries(vklabel_fusion PUBLIC vklabel::gpu vklabel::kernels vklabel::io PRIVATE vklabel::warnings vklabel::scene vklabel::util)
vklabel_add_shaders(
  TARGET vklabel_fusion
  NAMESPACE vklabel::fusion::shaders
  HEADER core/fusion/shaders.h
  SHADERS
    shaders/fuse_append.comp
    shaders/fuse_associate.comp
    shaders/fuse_cleanup.comp
    shaders/frame_unpack.comp
    shaders/fuse_update.comp
    shaders/graph_constraint_gather.comp
    shaders/graph_node_sample.comp
    shaders/intensity.comp
    shaders/intensity_gradient.comp
    shaders/map_subsample.comp
    shaders/predict_gather.comp
    shaders/predict_refresh.comp
    shaders/predict_splat.comp
    shaders/prediction_to_frame.comp
    shaders/surfel_deform.comp
    shaders/surfel_gather.comp
    shaders/surfel_node_weights.comp
    shaders/surfel_reactivate.comp
    shaders/track_select.comp
    shaders/track_solve.comp
    shaders/track_terms.comp
)
add_library(vklabel::fusion ALIAS vklabel_fusion)

add_subdirectory(reference)
target_link_libraries(vklabel_fusion PUBLIC vklabel::capture)
target_sources(vklabel_fusion PRIVATE scan_stats.cpp)
