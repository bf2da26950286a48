# Live input: frame streams (sensors, logs replayed in real time), recorders.
# OpenNI2 is required (Debian libopenni2-dev): a user with a sensor needs it, and its file device
# plays .oni recordings without one.
pkg_check_modules(OPENNI2 IMPORTED_TARGET GLOBAL libopenni2)
if(NOT OPENNI2_FOUND)
  message(FATAL_ERROR "vklabel needs OpenNI2 for sensors and .oni files: install the Debian package 'libopenni2-dev'")
endif()
add_library(vklabel_capture STATIC
  frame_mailbox.cpp
  openni2_stream.cpp
  recorder.cpp
)
target_link_libraries(vklabel_capture
  PUBLIC vklabel::types Threads::Threads
  PRIVATE vklabel::warnings)
target_link_libraries(vklabel_capture PUBLIC vklabel::io PRIVATE PkgConfig::OPENNI2)
add_library(vklabel::capture ALIAS vklabel_capture)
target_sources(vklabel_capture PRIVATE log_replay.cpp)
target_link_libraries(vklabel_capture PUBLIC vklabel::io)
