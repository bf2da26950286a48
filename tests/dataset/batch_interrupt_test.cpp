// Ctrl-C / SIGTERM on a local batch: the running workers (here a stand-in for `vklabel` that
// sleeps) get SIGTERM in their own process groups and are waited for; nothing is left running.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "core/batch/batch_job.h"
#include "core/batch/process.h"
#include "tests/support/test_support.h"

namespace vklabel::test {
namespace {

namespace fs = std::filesystem;

int countLines(const fs::path& p) {
  std::ifstream in(p);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

TEST(BatchInterrupt, SigintStopsEveryRunningWorkerAndSaysSo) {
  const fs::path dir = freshOutputDir("batch-interrupt");
  std::ofstream manifest(dir / "manifest.yaml");
  manifest << "scenes:\n";
  for (const char* name : {"a", "b", "c"}) {
    fs::create_directories(dir / name);
    manifest << "  - path: " << name << "\n    split: train\n";
  }
  manifest.close();
  // Each worker notes its start, and its SIGTERM; it would sleep far longer than the test runs.
  const fs::path worker = dir / "fake-vklabel.sh";
  std::ofstream(worker) << "#!/bin/sh\ntrap 'echo stopped >> \"" << (dir / "stopped").string()
                        << "\"; exit 143' TERM\necho $$ >> \"" << (dir / "started").string()
                        << "\"\nsleep 60 &\nwait\n";
  fs::permissions(worker, fs::perms::owner_all);

  batch::BatchOptions o;
  o.manifest = (dir / "manifest.yaml").string();
  o.stages = "render";
  o.vklabel = worker.string();
  const batch::BatchPlan plan = batch::makePlan(o);
  const pid_t self = ::getpid();
  std::thread interrupter([&] {  // once both workers run, as a user's Ctrl-C would
    for (int k = 0; k < 400 && countLines(dir / "started") < 2; ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    ::kill(self, SIGINT);
  });
  const auto t0 = std::chrono::steady_clock::now();
  const batch::BatchResult r = batch::runLocal(plan, 2, {batch::WorkerDevice{}});
  interrupter.join();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  EXPECT_EQ(r.interrupted_by, SIGINT);
  EXPECT_EQ(countLines(dir / "started"), 2) << "the third scene must not start after the interrupt";
  EXPECT_EQ(countLines(dir / "stopped"), 2) << "each running worker gets SIGTERM";
  EXPECT_EQ(r.scenes_failed, 2);
  EXPECT_LT(seconds, 30) << "the batch waited for its workers to finish instead of stopping them";
  std::ifstream pids(dir / "started");
  for (pid_t pid; pids >> pid;) EXPECT_FALSE(batch::processAlive(pid)) << "worker " << pid << " still runs";
}

}  // namespace
}  // namespace vklabel::test
