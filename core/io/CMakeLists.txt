add_library(vklabel_io STATIC
  files.cpp
  generation.cpp
  image_io.cpp
  png_runs.cpp
  ply.cpp
  yaml_file.cpp
  camera_file.cpp
  trajectory_io.cpp
  frame_source.cpp
  tum_source.cpp
  seven_scenes_source.cpp
  folder_source.cpp
  klg.cpp
  frame_ops.cpp
  frame_prefetcher.cpp
  sequence_view.cpp
)
target_link_libraries(vklabel_io
  PUBLIC vklabel::types yaml-cpp::yaml-cpp
  PRIVATE vklabel::warnings Threads::Threads PNG::PNG ZLIB::ZLIB PkgConfig::TURBOJPEG PkgConfig::LIBDEFLATE nlohmann_json::nlohmann_json)
add_library(vklabel::io ALIAS vklabel_io)
