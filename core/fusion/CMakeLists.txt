add_library(vklabel_fusion STATIC
  stages.cpp
  tracking_reference.cpp
  fusion_reference.cpp
  fusion_engine.cpp
)
target_link_libraries(vklabel_fusion PUBLIC vklabel::gpu vklabel::kernels PRIVATE vklabel::warnings vklabel::io)
add_library(vklabel::fusion ALIAS vklabel_fusion)
