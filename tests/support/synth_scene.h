#pragma once
// One small synthetic scene shared by the alignment and GUI tests: generated on first use (GPU, lavapipe in
// CI) into the test output folder and reused by later test processes while it is newer than the
// test binary. A file lock serialises concurrent ctest processes.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/gpu/context.h"
#include "core/synth/synth.h"
#include "tests/support/test_support.h"

namespace vklabel::test {

inline synth::SynthConfig alignSceneConfig(const std::filesystem::path& models) {
  synth::SynthConfig c;
  c.models_dir = models.string();
  // Two mugs: multiple instances of one mesh. (A mug whose handle no view shows has a free twist
  // about its axis; the near-full orbit shows every handle.)
  c.objects = {"003_cracker_box", "004_sugar_box", "006_mustard_bottle", "021_bleach_cleanser", "035_power_drill",
               "025_mug",         "025_mug"};
  c.frames = 16;
  c.intrinsics = test::centredCamera(320, 240, 262.5);
  c.orbit_degrees = 330.0;  // round the table, as a person labelling a scene records it
  c.seed = 5;
  return c;  // noise on (the default sensor model)
}

// The scene folder, generated (on $VKLABEL_TEST_DEVICE, default lavapipe, with validation) when
// missing or older than the test binary.
inline std::filesystem::path sharedAlignScene(const std::filesystem::path& models) {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(VKLABEL_TEST_OUTPUT_DIR);
  fs::create_directories(root);
  const fs::path dir = root / "align-synth-scene";
  const int fd = ::open((root / "align-synth-scene.lock").c_str(), O_CREAT | O_RDWR, 0644);
  ::flock(fd, LOCK_EX);
  std::error_code ec;
  const auto exe_time = fs::last_write_time("/proc/self/exe", ec);
  const bool fresh = fs::exists(dir / "objects.yaml") && !ec && fs::last_write_time(dir / "objects.yaml") > exe_time;
  if (!fresh) {
    fs::remove_all(dir);
    const gpu::Context ctx(gpu::ContextOptions{.device = testDevice(), .validation = true});
    synth::generate(ctx, alignSceneConfig(models), dir.string());
    for (const std::string& m : ctx.validationMessages()) ADD_FAILURE() << "Vulkan validation: " << m;
  }
  ::flock(fd, LOCK_UN);
  ::close(fd);
  return dir;
}

}  // namespace vklabel::test
