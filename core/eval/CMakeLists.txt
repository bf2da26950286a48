add_library(vklabel_eval STATIC
  association.cpp
  umeyama.cpp
  trajectory_metrics.cpp
  map_metrics.cpp
  plot.cpp
)
target_link_libraries(vklabel_eval PUBLIC vklabel::types vklabel::io PRIVATE vklabel::warnings)
add_library(vklabel::eval ALIAS vklabel_eval)
