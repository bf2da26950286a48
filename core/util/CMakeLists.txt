# Low-level helpers every module may link (no Vulkan, no other vklabel library).
add_library(vklabel_util STATIC
  interrupt.cpp
  thread_pool.cpp
)
target_include_directories(vklabel_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vklabel_util PUBLIC Threads::Threads PRIVATE vklabel::warnings)
add_library(vklabel::util ALIAS vklabel_util)
