// vklabel bench ...: the benchmarks of tools/vklabel/bench, one subcommand each.
#include "tools/vklabel/bench/bench.h"
#include "tools/vklabel/commands.h"

namespace vklabel::cli {

void registerBench(CLI::App& app, const GlobalOptions& global) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks (GPU timestamps; see docs/benchmarks.md)");
  bench->require_subcommand(1);
  registerBenchKernels(*bench, global);
  registerBenchFuse(*bench, global);
  registerBenchLoop(*bench, global);
  registerBenchRender(*bench, global);
  registerBenchIcp(*bench, global);
  registerBenchMesh(*bench, global);
  registerBenchGraph(*bench, global);
}

}  // namespace vklabel::cli
