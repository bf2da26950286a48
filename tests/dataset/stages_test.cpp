// The stage table (--stages) and the sbatch scripts of Slurm mode, without running anything.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/batch/batch_job.h"
#include "core/batch/process.h"
#include "core/batch/slurm.h"
#include "core/io/files.h"
#include "core/types/error.h"
#include "tests/support/test_support.h"

namespace vklabel::batch {
namespace {

namespace fs = std::filesystem;

std::string errorOf(const std::string& stages) {
  try {
    parseStages(stages);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Stages, TableOrderAndRefusals) {
  EXPECT_EQ(stageList(parseStages("dataset,render,fuse")), "fuse,render,dataset");
  EXPECT_EQ(stageList(parseStages("render")), "render");
  EXPECT_EQ(stageList(parseStages("render,mesh,fuse")), "fuse,mesh,render");
  EXPECT_NE(errorOf("render,paint").find("unknown stage 'paint' (known: fuse, mesh, render, dataset)"),
            std::string::npos);
  EXPECT_NE(errorOf("render,render").find("'render' given twice"), std::string::npos);
}

struct PlanFixture : ::testing::Test {
  fs::path dir = test::freshOutputDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  BatchPlan plan(const std::string& stages) {
    std::ofstream(dir / "m.yaml") << "output: ds\nscenes:\n  - {path: a, split: train}\n  - {path: b, split: val}\n"
                                     "  - {path: c, split: test, log: logs/c.klg}\n";
    return makePlan({.manifest = (dir / "m.yaml").string(), .stages = stages, .vklabel = "/bin/true"});
  }
};

TEST_F(PlanFixture, FuseNeedsALogPerScene) {
  try {
    plan("fuse,render");
    FAIL() << "a scene without log: was accepted for fuse";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("m.yaml:3: scene 'a': no 'log:' to fuse"), std::string::npos) << e.what();
  }
}

TEST_F(PlanFixture, SbatchScriptsListTheScenesWithWorkLeft) {
  const BatchPlan p = plan("render,dataset");
  EXPECT_EQ(p.state_dir, (dir / "m.batch").string());
  EXPECT_EQ(p.dataset_out, (dir / "ds").string());
  BatchState(p.state_dir).markDone("b", "render");  // scene 1 is done
  const SlurmJobs jobs = writeSlurmScripts(p, {.partition = "gpu", .time = "01:00:00", .extra = {"--mem=8G"}});
  EXPECT_EQ(jobs.scenes, (std::vector<int>{0, 2}));
  const std::string array = io::readTextFile(jobs.array_script);
  for (const std::string& line : std::vector<std::string>{"#!/bin/bash\n", "#SBATCH --array=0,2\n", "#SBATCH --gres=gpu:1\n", "#SBATCH --partition=gpu\n",
        "#SBATCH --time=01:00:00\n", "#SBATCH --mem=8G\n",
        "#SBATCH --output=" + (dir / "m.batch/logs/scene-%a.log").string() + "\n",
        "exec '/bin/true' 'batch' 'task' '" + (dir / "m.yaml").string() + "' '--stages' 'render,dataset' '--state' '" +
            (dir / "m.batch").string() + "' '--out' '" + (dir / "ds").string() + "' '--scene' \"$SLURM_ARRAY_TASK_ID\"\n"})
    EXPECT_NE(array.find(line), std::string::npos) << "no line " << line << " in\n" << array;
  const std::string whole = io::readTextFile(jobs.dataset_script);
  EXPECT_NE(whole.find("'--manifest-stages'"), std::string::npos) << whole;
  EXPECT_EQ(whole.find("--gres"), std::string::npos) << "after the render stage the dataset job needs no GPU:\n" << whole;
  const SlurmJobs alone = writeSlurmScripts(plan("dataset"), {});
  EXPECT_TRUE(alone.array_script.empty()) << "no per-scene stage";
  EXPECT_NE(io::readTextFile(alone.dataset_script).find("#SBATCH --gres=gpu:1"), std::string::npos)
      << "without the render stage the dataset stage renders";
  EXPECT_TRUE(fs::status(jobs.array_script).permissions() != fs::perms::none);

  // With every scene done only the dataset job is left.
  BatchState(p.state_dir).markDone("a", "render");
  BatchState(p.state_dir).markDone("c", "render");
  const SlurmJobs rest = writeSlurmScripts(p, {});
  EXPECT_TRUE(rest.scenes.empty());
  EXPECT_TRUE(rest.array_script.empty());
  EXPECT_FALSE(rest.dataset_script.empty());
}

TEST_F(PlanFixture, StatusReadsTheMarkers) {
  const BatchPlan p = plan("render,dataset");
  const BatchState st(p.state_dir);
  st.markDone("a", "render", "0", 2.5);
  st.markFailed("b", "render", 3);
  st.markRunning("c", "render", "1");  // this process: alive
  const auto status = batchStatus(p);
  ASSERT_EQ(status.size(), 4u);
  EXPECT_EQ(status[0].state, UnitState::Done);
  EXPECT_EQ(status[0].device, "0");
  EXPECT_DOUBLE_EQ(status[0].seconds, 2.5);
  EXPECT_EQ(status[1].state, UnitState::Failed);
  EXPECT_EQ(status[1].detail, "render failed with status 3");
  EXPECT_EQ(status[2].state, UnitState::Running);
  EXPECT_EQ(status[2].detail, "render running on " + hostName() + " (pid " + std::to_string(::getpid()) + ", device 1)");
  EXPECT_EQ(status[3].name, "dataset");
  EXPECT_EQ(status[3].state, UnitState::Pending);
  EXPECT_EQ(status[1].log, (dir / "m.batch/logs/scene-1.log").string());
  EXPECT_EQ(scenesToRun(p), (std::vector<int>{1, 2}));
  st.markFailed("b", "render", 3, "1");
  EXPECT_EQ(batchStatus(p)[1].detail, "render failed with status 3 on device 1");
  EXPECT_EQ(batchStatus(p)[1].device, "1");
}

}  // namespace
}  // namespace vklabel::batch
