// The README's "typical scene" block, run verbatim on the shared 7-Scenes kitchen: a user's first
// commands must work as printed. The block is read from README.md at test time, so an edit that
// breaks it fails here. It runs in a folder of its own where `../shared/data` is the data folder,
// with the built vklabel first on PATH; then every object it aligned must have labels.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/scene/scene.h"
#include "tests/support/test_support.h"

namespace fs = std::filesystem;
using namespace vklabel;

namespace {

// The lines of the first ```bash block after the line that starts "A typical scene:", without the fences;
// empty when README.md has no such block.
std::string typicalSceneBlock(const fs::path& readme) {
  std::ifstream in(readme);
  std::string line, block;
  enum { kBefore, kHeading, kInside } state = kBefore;
  while (std::getline(in, line)) {
    if (state == kBefore && line.rfind("A typical scene:", 0) == 0) state = kHeading;
    else if (state == kHeading && line == "```bash") state = kInside;
    else if (state == kInside && line == "```") return block;
    else if (state == kInside) block += line + "\n";
  }
  return {};
}

std::string quoted(const fs::path& p) {
  std::string q(1, '\'');
  q += p.string();
  q += '\'';
  return q;
}

}  // namespace

TEST(ReadmeTypicalScene, RunsVerbatimOnTheSevenScenesKitchen) {
  VKLABEL_REQUIRE_DATA(kitchen, "7scenes-redkitchen-seq01");
  const fs::path readme = fs::path(VKLABEL_SOURCE_DIR) / "README.md";
  const std::string block = typicalSceneBlock(readme);
  ASSERT_FALSE(block.empty()) << readme << ": no ```bash block after a line starting 'A typical scene:'";

  // work/ is the user's folder; ../shared/data from it is the test data, as from a checkout.
  const fs::path root = test::freshOutputDir("readme-typical-scene");
  const fs::path work = root / "work";
  fs::create_directories(work);
  fs::create_directories(root / "shared");
  fs::create_directory_symlink(fs::absolute(test::dataDir()), root / "shared" / "data");
  const fs::path script = root / "typical_scene.sh";
  std::ofstream(script) << block;

  const fs::path bin = fs::path(test::vklabelBinary()).parent_path();
  std::string out;
  const int rc = test::runCommand("cd " + quoted(work) + " && PATH=" + quoted(bin) + ":\"$PATH\" bash -eu -o pipefail " +
                                      quoted(script),
                                  &out);
  ASSERT_EQ(rc, 0) << "the README block (" << script << ") failed:\n" << out;

  // Every object the block placed has visible labels in the BOP output of its render.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(block, m, std::regex(R"(vklabel render (\S+))"))) << "the block renders no scene";
  const fs::path scene_dir = work / m[1].str();
  const scene::Scene s = scene::loadScene(scene_dir.string());
  std::set<std::string> placed;
  for (const auto& p : scene::loadObjects(s.path(s.files.objects))) placed.insert(p.object);
  ASSERT_FALSE(placed.empty()) << "the block aligned no object:\n" << out;
  std::string stats;
  ASSERT_EQ(test::runCommand(test::vklabelBinary() + " stats " + quoted(scene_dir / "labels" / "bop") + " --json", &stats), 0)
      << stats;
  const nlohmann::json j = nlohmann::json::parse(stats.substr(stats.find('{')));
  for (const std::string& name : placed) {
    int visible = 0;
    for (const auto& o : j.at("objects"))
      if (o.at("name") == name) visible = o.at("instances").get<int>();
    EXPECT_GT(visible, 0) << name << " is placed but has no visible label in any frame:\n" << stats;
  }
  EXPECT_TRUE(fs::is_regular_file(scene_dir / "labels" / "coco" / "instances.json"));
  EXPECT_FALSE(fs::is_empty(scene_dir / "labels" / "labelfusion" / "images"));
}
