add_library(vklabel_gpu STATIC
  context.cpp
  timing.cpp
  buffer.cpp
  image.cpp
  pipeline.cpp
  graphics.cpp
)
target_link_libraries(vklabel_gpu
  PUBLIC vklabel::types Vulkan::Vulkan Threads::Threads
  PRIVATE vklabel::warnings)
add_library(vklabel::gpu ALIAS vklabel_gpu)
