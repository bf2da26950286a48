// The text files a user edits or a tool writes: camera files (YAML, JSON, 7-Scenes K), trajectories
// (TUM, Redwood .log), objects.yaml and object_data.yaml; the first byte picks the reader.
#include "core/io/camera_file.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  using namespace vklabel;
  const uint8_t pick = data[0] % 7;
  static const char* const kNames[] = {"camera.yaml", "camera.json", "camera-intrinsics.txt", "trajectory.txt",
                                       "trajectory.log", "objects.yaml", "object_data.yaml"};
  const std::string path = fuzz::writeInput(kNames[pick], data + 1, size - 1);
  fuzz::expectOnlyVklabelErrors([&] {
    switch (pick) {
      case 0: case 1: case 2: io::readCameraFile(path); break;
      case 3: io::readTumTrajectory(path); break;
      case 4: io::readRedwoodLog(path); break;
      case 5: scene::loadObjects(path); break;
      default: mesh::ObjectLibrary::load(path); break;
    }
  });
  return 0;
}
