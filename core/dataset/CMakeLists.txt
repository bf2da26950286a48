# Many scenes into one dataset (docs/dataset.md): the manifest, the dataset job that merges the
# scenes' rendered labels into one BOP / COCO / LabelFusion dataset, and dataset statistics.
add_library(vklabel_dataset STATIC
  manifest.cpp
  scene_labels.cpp
  dataset_files.cpp
  dataset_job.cpp
  stats.cpp
)
target_link_libraries(vklabel_dataset
  PUBLIC vklabel::types vklabel::render vklabel::export vklabel::gpu
  PRIVATE vklabel::warnings vklabel::io vklabel::eval vklabel::scene yaml-cpp::yaml-cpp nlohmann_json::nlohmann_json)
add_library(vklabel::dataset ALIAS vklabel_dataset)
