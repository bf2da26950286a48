#pragma once
// Private to core/dataset: one scene's rendered labels as the dataset job reads them, and the
// per-dataset files built from all scenes.
#include <functional>
#include <string>
#include <vector>

#include "core/dataset/dataset_job.h"
#include "core/export/output.h"

namespace vklabel::dataset::detail {

using exporters::detail::Json;

// SCENE/labels as `vklabel render` writes it (docs/export.md).
struct SceneLabels {
  std::string bop_scene;    // labels/bop/train/000000
  std::string bop_models;   // labels/bop/models
  std::string coco_file;    // labels/coco/instances.json
  std::string labelfusion;  // labels/labelfusion
  std::string fingerprint;  // the render's input digest (.frames/inputs)
  std::vector<int> im_ids;  // rendered log frames, ascending
};

// Checks that every format is there and complete for every frame the BOP scene lists (each
// exporter's own frameFiles), and that the per-scene files cover every frame record. Throws
// naming `s.where` and how to fix it (`vklabel render SCENE`).
SceneLabels inspectLabels(const ManifestScene& s);

// One scene as placed in the dataset.
struct PlacedScene {
  const ManifestScene* entry = nullptr;
  int id = 0;  // BOP scene id
  SceneLabels labels;
};

// OUT/coco_SPLIT.json for each split with scenes. Image ids are scene_id * kImagesPerScene +
// im_id (stable when scenes are added); annotation ids count from 1 per file.
constexpr long long kImagesPerScene = 1000000;
std::vector<SplitSummary> writeCocoSplits(const std::string& out, const std::vector<PlacedScene>& scenes);
// OUT/models/: every scene's obj_*.ply (the same obj_id must be the same file in every scene) and
// one models_info.json merged from the scenes'. Returns the number of models.
int writeModels(const std::string& out, const std::vector<PlacedScene>& scenes);
// OUT/test_targets_bop19.json (visib_fract >= 0.1, as bop_toolkit's get_im_targets), camera.json,
// dataset_info.md.
void writeDatasetFiles(const std::string& out, const std::vector<PlacedScene>& scenes,
                       const std::function<void(const std::string&)>& warning);

// Links (else copies) every file under `from` into `to`, skipping hidden entries and temporary files;
// appends the files' paths relative to `base` to *files.
void linkTree(const std::string& from, const std::string& to, const std::string& base, std::vector<std::string>* files);

}  // namespace vklabel::dataset::detail
