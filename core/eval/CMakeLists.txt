add_library(vklabel_eval STATIC
  association.cpp
  umeyama.cpp
  trajectory_metrics.cpp
  map_metrics.cpp
  plot.cpp
  pose_errors.cpp
  label_metrics.cpp
)
target_link_libraries(vklabel_eval PUBLIC vklabel::types vklabel::io PRIVATE vklabel::warnings nanoflann::nanoflann)
add_library(vklabel::eval ALIAS vklabel_eval)
