// io::Generation, the one way `fuse`, `mesh`, `library` and `dataset build` replace their outputs:
// readers see the whole old set until the commit and the whole new set after it; an uncommitted
// generation (an error, a kill) leaves the folder as it was and is removed by the next writer; a
// second writer is refused. And io::fileIsComplete, render's resume check.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/io/files.h"
#include "core/io/generation.h"
#include "core/io/image_io.h"
#include "tests/io/io_test_util.h"

namespace fs = std::filesystem;
using namespace vklabel;

namespace {

std::string text(const fs::path& p) {
  const auto b = test::readBytes(p);
  return std::string(b.begin(), b.end());
}

void put(io::Generation& g, const std::string& name, const std::string& content) {
  io::writeFileAtomic(g.path(name), content.data(), content.size());
}

// Folder entries other than the generations' own.
std::vector<std::string> shown(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename() != ".generations") names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

TEST(Generation, ReadersSeeTheOldSetUntilTheCommitAndTheNewOneAfter) {
  const fs::path dir = test::freshOutputDir("generation_switch");
  test::writeText(dir / "a.txt", "old a");  // a folder written before generations existed
  test::writeText(dir / "b.txt", "old b");
  test::writeText(dir / "mine.txt", "the user's");
  {
    io::Generation g(dir.string());
    put(g, "a.txt", "new a");
    put(g, "b.txt", "new b");
    put(g, "c.txt", "new c");
    EXPECT_EQ(text(dir / "a.txt"), "old a");
    EXPECT_FALSE(fs::exists(dir / "c.txt"));
    g.commit();
  }
  EXPECT_EQ(text(dir / "a.txt"), "new a");
  EXPECT_EQ(text(dir / "b.txt"), "new b");
  EXPECT_EQ(text(dir / "c.txt"), "new c");
  EXPECT_EQ(text(dir / "mine.txt"), "the user's");  // not written by the generation: left alone
  EXPECT_TRUE(fs::is_symlink(dir / "a.txt"));
  EXPECT_FALSE(fs::is_symlink(dir / "mine.txt"));
  EXPECT_EQ(io::generationEntries(dir.string()), (std::vector<std::string>{"a.txt", "b.txt", "c.txt"}));

  // A second generation writing only b: a and c are carried over; the old generation is gone.
  {
    io::Generation g(dir.string());
    put(g, "b.txt", "newer b");
    g.commit();
  }
  EXPECT_EQ(text(dir / "a.txt"), "new a");
  EXPECT_EQ(text(dir / "b.txt"), "newer b");
  EXPECT_EQ(text(dir / "c.txt"), "new c");
  int generations = 0;
  for (const auto& e : fs::directory_iterator(dir / ".generations")) generations += e.path().filename().string()[0] == 'g';
  EXPECT_EQ(generations, 1);
  EXPECT_EQ(io::currentGeneration(dir.string()), fs::canonical(dir / ".generations" / "current").string());
}

TEST(Generation, AFileReplacedByRenameSinceIsTakenInAsItIs) {
  const fs::path dir = test::freshOutputDir("generation_replaced");
  {
    io::Generation g(dir.string());
    put(g, "scene.yaml", "v1");
    put(g, "map.ply", "m1");
    g.commit();
  }
  const std::string v2 = "v2 by another command";
  io::writeFileAtomic((dir / "scene.yaml").string(), v2.data(), v2.size());  // as saveScene does
  EXPECT_FALSE(fs::is_symlink(dir / "scene.yaml"));
  {
    io::Generation g(dir.string());
    put(g, "map.ply", "m2");
    g.commit();
  }
  EXPECT_EQ(text(dir / "scene.yaml"), v2);
  EXPECT_TRUE(fs::is_symlink(dir / "scene.yaml"));
  EXPECT_EQ(text(dir / "map.ply"), "m2");
}

TEST(Generation, UncommittedLeavesTheFolderAsItWasAndIsCleanedUpNextTime) {
  const fs::path dir = test::freshOutputDir("generation_uncommitted");
  {
    io::Generation g(dir.string());
    put(g, "a.txt", "one");
    g.commit();
  }
  std::string stale;
  {
    io::Generation g(dir.string());  // an error before the commit
    put(g, "a.txt", "two");
    put(g, "b.txt", "two");
    stale = g.dir();
  }
  EXPECT_EQ(text(dir / "a.txt"), "one");
  EXPECT_FALSE(fs::exists(dir / "b.txt"));
  EXPECT_FALSE(fs::exists(stale));

  // A killed run's generation and temporary link are left on disk: the next writer removes them.
  fs::create_directories(dir / ".generations" / "g-000042");
  test::writeText(dir / ".generations" / "g-000042" / "a.txt", "killed");
  fs::create_symlink(".generations/current/a.txt", dir / "a.txt.link-999");
  {
    io::Generation g(dir.string());
    EXPECT_FALSE(fs::exists(dir / ".generations" / "g-000042"));
    EXPECT_FALSE(fs::is_symlink(dir / "a.txt.link-999"));
  }
  EXPECT_EQ(text(dir / "a.txt"), "one");
}

TEST(Generation, CarryingNothingDropsWhatTheNewOneLacks) {
  const fs::path dir = test::freshOutputDir("generation_nothing");
  {
    io::Generation g(dir.string(), io::CarryOver::Nothing);
    put(g, "coco_train.json", "{}");
    put(g, "coco_val.json", "{}");
    fs::create_directories(g.path("train/000000"));
    put(g, "train/000000/x.png", "png");
    g.commit();
  }
  EXPECT_EQ(text(dir / "train" / "000000" / "x.png"), "png");
  {
    io::Generation g(dir.string(), io::CarryOver::Nothing);
    put(g, "coco_train.json", "{\"a\": 1}");
    g.commit();
  }
  EXPECT_EQ(shown(dir), std::vector<std::string>{"coco_train.json"});
}

TEST(Generation, ASecondWriterIsRefusedNamingTheFolder) {
  const fs::path dir = test::freshOutputDir("generation_locked");
  io::Generation first(dir.string());
  test::expectError([&] { io::Generation second(dir.string()); },
                    {dir.filename().string(), "another vklabel command is writing this folder"});
}

TEST(Generation, AFolderThatCannotBeWrittenIsRefusedBeforeAnyWork) {
  test::expectError([] { io::Generation g("/proc/vklabel-cannot-be-here"); },
                    {"/proc/vklabel-cannot-be-here", "cannot"});
}

TEST(FileIsComplete, TruncatedPngAndJsonAreNotCountedAsDone) {
  const fs::path dir = test::freshOutputDir("file_is_complete");
  ImageU16 img(64, 48);
  for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = uint16_t(i * 7919);
  io::writePngU16((dir / "depth.png").string(), img);
  EXPECT_TRUE(io::fileIsComplete((dir / "depth.png").string()));
  const std::vector<uint8_t> png = test::readBytes(dir / "depth.png");
  for (const size_t keep : {png.size() - 1, png.size() - 12, png.size() / 2, size_t(40), size_t(8)}) {
    test::writeBytes(dir / "cut.png", std::vector<uint8_t>(png.begin(), png.begin() + long(keep)));
    EXPECT_FALSE(io::fileIsComplete((dir / "cut.png").string())) << keep << " of " << png.size() << " bytes";
  }
  std::vector<uint8_t> flipped = png;
  flipped[png.size() / 2] ^= 0x40;  // a damaged byte inside the image data: its chunk's CRC fails
  test::writeBytes(dir / "flipped.png", flipped);
  EXPECT_FALSE(io::fileIsComplete((dir / "flipped.png").string()));

  test::writeText(dir / "gt.json", "{\"0\": [{\"obj_id\": 1}]}");
  test::writeText(dir / "cut.json", "{\"0\": [{\"obj_id\": 1}");
  test::writeText(dir / "utime.txt", "");
  EXPECT_TRUE(io::fileIsComplete((dir / "gt.json").string()));
  EXPECT_FALSE(io::fileIsComplete((dir / "cut.json").string()));
  EXPECT_FALSE(io::fileIsComplete((dir / "utime.txt").string()));
  EXPECT_FALSE(io::fileIsComplete((dir / "missing.png").string()));
}
