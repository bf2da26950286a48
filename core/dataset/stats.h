#pragma once
// Statistics of a BOP dataset (`vklabel stats`, docs/dataset.md): instances per object, their
// visibility, a montage of images with their labels, and bar charts. Reads what `vklabel dataset
// build` writes (or one scene's labels/bop): train/val/test scene folders with scene_gt.json,
// scene_gt_info.json, rgb/ and mask_visib/; object names from the COCO files' categories.
#include <array>
#include <string>
#include <vector>

#include "core/types/image.h"

namespace vklabel::dataset {

constexpr int kVisibilityBins = 10;  // visib_fract in [0, 0.1), ..., [0.9, 1.0]

struct ObjectStats {
  int obj_id = 0;
  std::string name;   // COCO category name, else "obj_OOOOOO"
  int instances = 0;  // ground-truth entries with visible pixels
  int hidden = 0;     // entries listed but not visible at all (out of view or occluded)
  std::array<int, kVisibilityBins> visibility{};  // of the visible instances
  double mean_visib_fract = 0.0;
};

struct SplitStats {
  std::string split;
  int scenes = 0, images = 0, instances = 0;
};

struct DatasetStats {
  std::string root;
  std::vector<SplitStats> splits;    // those present, in train, val, test order
  std::vector<ObjectStats> objects;  // by obj_id
  std::array<int, kVisibilityBins> visibility{};  // every visible instance
  int images = 0, instances = 0;
};

// Throws vklabel::Error naming the file when the folder is not a BOP dataset.
DatasetStats computeStats(const std::string& dataset_dir);
std::string statsText(const DatasetStats& stats);
std::string statsJson(const DatasetStats& stats);

// Up to `count` images spread evenly over the dataset, each with its visible masks blended in
// the label palette (exporters::labelColor by obj_id), in a grid `columns` wide, each tile
// `tile_width` pixels wide.
ImageRgb8 renderMontage(const std::string& dataset_dir, int count = 12, int columns = 4, int tile_width = 320);
// DIR/instances_per_object.png and DIR/visibility.png.
void writeStatsPlots(const std::string& dir, const DatasetStats& stats);

}  // namespace vklabel::dataset
