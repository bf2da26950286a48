add_library(vklabel_synth STATIC
  procedural.cpp
  layout.cpp
  depth_noise.cpp
  generate.cpp
  loop_room.cpp
)
target_link_libraries(vklabel_synth
  PUBLIC vklabel::types vklabel::gpu
  PRIVATE vklabel::warnings vklabel::render vklabel::io vklabel::mesh vklabel::scene vklabel::util)
add_library(vklabel::synth ALIAS vklabel_synth)
