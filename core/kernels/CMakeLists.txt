add_library(vklabel_kernels STATIC
  depth_kernels.cpp
  reduction.cpp
)
target_link_libraries(vklabel_kernels PUBLIC vklabel::gpu PRIVATE vklabel::warnings)
vklabel_add_shaders(
  TARGET vklabel_kernels
  NAMESPACE vklabel::kernels::shaders
  HEADER core/kernels/shaders.h
  SHADERS
    shaders/bilateral.comp
    shaders/compact.comp
    shaders/count_keys.comp
    shaders/pyramid.comp
    shaders/reduce.comp
    shaders/vertex_normal.comp
)
add_library(vklabel::kernels ALIAS vklabel_kernels)

# The kernels' CPU references, which define what the GPU versions compute: linked by tests only.
add_library(vklabel_kernels_reference STATIC
  reference/depth_kernels_reference.cpp
  reference/reduction_reference.cpp
)
target_link_libraries(vklabel_kernels_reference PUBLIC vklabel::kernels PRIVATE vklabel::warnings)
add_library(vklabel::kernels_reference ALIAS vklabel_kernels_reference)
