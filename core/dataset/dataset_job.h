#pragma once
// The dataset job: many rendered scene folders into one dataset (docs/dataset.md). A library
// call, so `vklabel dataset build`, `vklabel batch` and a Python binding run the same job.
//
//   OUT/camera.json, dataset_info.md, test_targets_bop19.json
//   OUT/models/obj_OOOOOO.ply, models_info.json       (the scenes' BOP models, symmetries kept)
//   OUT/{train,val,test}/SSSSSS/...                    BOP scenewise, scene id = manifest position
//   OUT/coco_{train,val,test}.json                     COCO per split; file_name relative to OUT
//   OUT/labelfusion/logs/NAME/...                      LabelFusion's layout per log
//
// Each scene's labels (SCENE/labels, written by `vklabel render`) are linked into the dataset
// (hard links, copies across file systems). The whole dataset is one generation of OUT
// (io/generation.h), switched in when complete: a kill, a full disk or an error leaves the
// previous dataset as it was. A scene whose record in OUT/.scenes/ matches its labels and whose
// files are all there with their sizes is kept (linked from the previous dataset); the others are
// placed from their labels. The per-dataset files are rebuilt from every scene on each run.
#include <functional>
#include <string>
#include <vector>

#include "core/dataset/manifest.h"
#include "core/gpu/context.h"
#include "core/render/label_job.h"

namespace vklabel::dataset {

struct DatasetJobOptions {
  std::string manifest;
  std::string out_dir;  // empty: the manifest's `output:`
  // Render what a scene's labels miss through render::runLabelJob (a GPU is opened on first need);
  // false: use the labels as they are and refuse incomplete ones.
  bool render_missing = true;
  // Settings of those label jobs; scene, formats and out_dir are set per scene.
  render::LabelJobOptions render;
};

enum class SceneOutcome { Kept, Added, Replaced };

struct DatasetJobObserver {
  std::function<void(const std::string&)> warning;
  // Before a scene's label job runs (only when render_missing).
  std::function<void(const ManifestScene&)> rendering;
  std::function<void(const ManifestScene&, int scene_id, SceneOutcome, int images)> scene;
  render::LabelJobObserver render;  // handed to each label job
};

struct SplitSummary {
  std::string split;
  int scenes = 0, images = 0, annotations = 0;
};

struct DatasetJobResult {
  std::string out_dir;
  int kept = 0, added = 0, replaced = 0;  // scenes
  int rendered_frames = 0;                // by label jobs of this run
  std::vector<SplitSummary> splits;       // the splits that have scenes, in train, val, test order
  int objects = 0;                        // models in OUT/models
};

// `gpu` gives the device for label jobs; it is called only when a scene needs rendering.
DatasetJobResult buildDataset(const DatasetJobOptions& options, const std::function<const gpu::Context&()>& gpu,
                              const DatasetJobObserver& observer = {});

}  // namespace vklabel::dataset
