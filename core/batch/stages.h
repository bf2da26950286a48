#pragma once
// The stages a batch runs per scene (docs/dataset.md), as one table: each row says how to run the
// stage as a `vklabel` subcommand. A stage that does not exist yet has a row with the reason, so
// `--stages` refuses it by name until it lands (adding it is filling in its row).
#include <functional>
#include <string>
#include <vector>

#include "core/dataset/manifest.h"

namespace vklabel::batch {

// What a stage's command is made from.
struct StageInputs {
  const dataset::Manifest* manifest = nullptr;
  const dataset::ManifestScene* scene = nullptr;  // null for a stage over the whole manifest
  std::string dataset_out;                        // the dataset folder (dataset stage)
  bool render_in_batch = false;                   // the batch renders every scene itself
};

struct Stage {
  std::string name;
  bool per_scene = true;  // false: runs once, after every scene's stages succeeded
  // Arguments after `vklabel [--device D]`; throws vklabel::Error naming the manifest entry when an
  // input is missing (a scene without `log:` for fuse).
  std::function<std::vector<std::string>(const StageInputs&)> arguments;
};

// Every stage, in the order a batch runs them.
const std::vector<Stage>& stageTable();

// "fuse,render,dataset" -> the stages in table order. Unknown and repeated names
// throw vklabel::Error naming the stage and what to do.
std::vector<const Stage*> parseStages(const std::string& list);
std::string stageList(const std::vector<const Stage*>& stages);  // "fuse,render,dataset"

}  // namespace vklabel::batch
