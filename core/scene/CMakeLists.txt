add_library(vklabel_scene STATIC
  scene.cpp
)
target_link_libraries(vklabel_scene PUBLIC vklabel::types PRIVATE vklabel::warnings vklabel::io yaml-cpp::yaml-cpp)
add_library(vklabel::scene ALIAS vklabel_scene)
