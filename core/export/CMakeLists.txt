# Dataset exporters (LabelFusion, BOP, COCO) and the `vklabel render` pipeline that feeds them.
add_library(vklabel_export STATIC
  output.cpp
  labelfusion.cpp
  bop.cpp
  coco.cpp
  exporter.cpp
  render_scene.cpp
)
target_link_libraries(vklabel_export
  PUBLIC vklabel::types vklabel::gpu vklabel::render vklabel::util
  PRIVATE vklabel::warnings vklabel::io vklabel::mesh vklabel::scene nlohmann_json::nlohmann_json)
add_library(vklabel::export ALIAS vklabel_export)
