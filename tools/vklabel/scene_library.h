#pragma once
// Recording an object library in a scene's scene.yaml: `library use`, `library init --scene` and
// `mesh --object --library` (a scene with no library takes the one its object went into).
#include <string>

namespace vklabel::cli {

// Loads library_file (a scene never points at a broken library), writes it into
// scene_folder/scene.yaml as one new generation of the folder (docs/reliability.md), prints it.
void useLibrary(const std::string& scene_folder, const std::string& library_file);

}  // namespace vklabel::cli
