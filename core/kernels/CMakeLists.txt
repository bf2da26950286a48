add_library(vklabel_kernels STATIC
  depth_kernels.cpp
  reduction.cpp
)
target_link_libraries(vklabel_kernels PUBLIC vklabel::gpu PRIVATE vklabel::warnings)
add_library(vklabel::kernels ALIAS vklabel_kernels)
