add_library(vklabel_eval STATIC
  association.cpp
  umeyama.cpp
  trajectory_metrics.cpp
  map_metrics.cpp
  mesh_metrics.cpp
  plot.cpp
  pose_errors.cpp
  label_metrics.cpp
  label_images.cpp
)
target_link_libraries(vklabel_eval PUBLIC vklabel::types vklabel::io PRIVATE vklabel::warnings nanoflann::nanoflann)
add_library(vklabel::eval ALIAS vklabel_eval)

# Scene folders scored against each other (`vklabel eval poses`): needs the label rasteriser for
# VSD, so it is apart from the plain metrics above.
add_library(vklabel_eval_scene STATIC scene_poses.cpp)
target_link_libraries(vklabel_eval_scene
  PUBLIC vklabel::eval vklabel::gpu
  PRIVATE vklabel::warnings vklabel::render vklabel::scene vklabel::mesh vklabel::io)
add_library(vklabel::eval_scene ALIAS vklabel_eval_scene)
