# Dataset format writers (LabelFusion, BOP, COCO) and their shared output code. They take plain
# per-frame inputs (core/types/labels.h); the label job (core/render/label_job.h) feeds them.
add_library(vklabel_export STATIC
  output.cpp
  label_colors.cpp
  labelfusion.cpp
  bop.cpp
  coco.cpp
  exporter.cpp
  export_times.cpp
)
target_link_libraries(vklabel_export
  PUBLIC vklabel::types vklabel::util
  PRIVATE vklabel::warnings vklabel::io vklabel::mesh nlohmann_json::nlohmann_json)
add_library(vklabel::export ALIAS vklabel_export)
