# CPU references of the fusion kernels: what the GPU passes compute, for the parity tests (and
# the kernel benchmark's synthetic maps). Never linked by vklabel_fusion.
add_library(vklabel_fusion_reference STATIC
  fusion_reference.cpp
  tracking_reference.cpp
)
target_link_libraries(vklabel_fusion_reference PUBLIC vklabel::fusion PRIVATE vklabel::warnings)
add_library(vklabel::fusion_reference ALIAS vklabel_fusion_reference)
