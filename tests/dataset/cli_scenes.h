#pragma once
// Three small synthetic scenes and a manifest of them, made once per test binary through the CLI,
// and the helpers the dataset and batch CLI tests share.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/test_support.h"

namespace vklabel::test {

namespace fs = std::filesystem;

// FOLDER/{kitchen,office,lab} (train, val, test), 3 frames at 96x72 each, and FOLDER/manifest.yaml
// (output: FOLDER/dataset). Empty when the YCB models are not there.
inline fs::path cliScenes(const std::string& name) {
  const fs::path models = dataPath("ycb-models");
  if (models.empty()) return {};
  const fs::path dir = freshOutputDir(name);
  const char* objects[] = {"003_cracker_box 005_tomato_soup_can", "005_tomato_soup_can 025_mug", "003_cracker_box 025_mug"};
  const char* names[] = {"kitchen", "office", "lab"};
  const char* splits[] = {"train", "val", "test"};
  std::ofstream manifest(dir / "manifest.yaml");
  manifest << "output: dataset\nscenes:\n";
  for (int k = 0; k < 3; ++k) {
    int rc = 0;
    const std::string out = runVklabel("synth '" + (dir / names[k]).string() + "' --models '" + models.string() +
                                         "' --objects " + objects[k] + " --frames 3 --width 96 --height 72 --seed " +
                                         std::to_string(k + 1),
                                     &rc);
    EXPECT_EQ(rc, 0) << out;
    manifest << "  - path: " << names[k] << "\n    split: " << splits[k] << "\n";
  }
  return dir;
}

// 'PATH' for a shell command line.
inline std::string quoted(const fs::path& p) {
  std::string q = "'";
  q += p.string();
  q += '\'';
  return q;
}

inline std::string readText(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace vklabel::test
