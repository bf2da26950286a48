# Live input: frame streams (sensors, logs replayed in real time), recorders.
add_library(vklabel_capture STATIC
  frame_mailbox.cpp
)
target_link_libraries(vklabel_capture
  PUBLIC vklabel::types Threads::Threads
  PRIVATE vklabel::warnings)
add_library(vklabel::capture ALIAS vklabel_capture)
target_sources(vklabel_capture PRIVATE log_replay.cpp)
target_link_libraries(vklabel_capture PUBLIC vklabel::io)
