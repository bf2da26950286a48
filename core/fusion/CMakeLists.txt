add_library(vklabel_fusion STATIC
  fusion_config.cpp
  stages.cpp
  tracking_reference.cpp
  fusion_reference.cpp
  fusion_engine.cpp
  deformation_graph.cpp
  ferns.cpp
  loop_closure.cpp
)
target_link_libraries(vklabel_fusion PUBLIC vklabel::gpu vklabel::kernels PRIVATE vklabel::warnings vklabel::io Ceres::ceres)
add_library(vklabel::fusion ALIAS vklabel_fusion)
