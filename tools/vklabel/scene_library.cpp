#include "tools/vklabel/scene_library.h"

#include <cstdio>
#include <filesystem>

#include "core/io/generation.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"

namespace vklabel::cli {

void useLibrary(const std::string& scene_folder, const std::string& library_file) {
  scene::Scene s = scene::loadScene(scene_folder);
  mesh::ObjectLibrary::load(library_file);
  s.files.library = std::filesystem::absolute(library_file).lexically_normal().string();
  io::Generation generation(s.folder);
  scene::saveScene(s, generation);
  generation.commit();
  std::printf("scene %s uses the library %s\n", s.folder.c_str(), s.files.library.c_str());
}

}  // namespace vklabel::cli
