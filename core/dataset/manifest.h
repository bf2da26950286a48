#pragma once
// The manifest of a many-scene dataset (docs/dataset.md): which scene folders go into it, and the
// split of each. `vklabel dataset build` and `vklabel batch` read the same file.
//
//   output: dataset            # optional: the dataset folder (relative to the manifest)
//   scenes:
//     - path: scenes/kitchen   # scene folder (docs/scene.md), relative to the manifest
//       split: train           # train, val or test
//       name: kitchen          # optional, default the folder's name; unique
//       log: logs/kitchen.klg  # optional: the RGB-D log, for batch's fuse stage
#include <string>
#include <vector>

namespace vklabel::dataset {

struct ManifestScene {
  std::string path;   // absolute scene folder
  std::string split;  // "train", "val" or "test"
  std::string name;   // unique within the manifest
  std::string log;    // absolute, empty when not given
  int line = 0;       // 1-based line of the entry in the manifest, for messages
  std::string where;  // "MANIFEST:LINE: scene 'NAME'", how messages name the entry
};

struct Manifest {
  std::string path;    // absolute manifest file
  std::string output;  // absolute, empty when the manifest names none
  std::vector<ManifestScene> scenes;  // in file order: the BOP scene id is the position
};

const std::vector<std::string>& splitNames();  // train, val, test

// Reads and checks the manifest. Errors name the file and line: unknown keys, a missing path,
// an unknown split, duplicate names or paths.
Manifest loadManifest(const std::string& path);

}  // namespace vklabel::dataset
