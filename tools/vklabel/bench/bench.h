#pragma once
// The benchmarks behind `vklabel bench ...` (docs/benchmarks.md), each added to the `bench`
// subcommand by registerBench (tools/vklabel/cmd_bench.cpp).
#include <CLI/CLI.hpp>

#include "tools/vklabel/commands.h"

namespace vklabel::cli {

void registerBenchKernels(CLI::App& bench, const GlobalOptions& global);
void registerBenchFuse(CLI::App& bench, const GlobalOptions& global);
void registerBenchLoop(CLI::App& bench, const GlobalOptions& global);
void registerBenchRender(CLI::App& bench, const GlobalOptions& global);
void registerBenchIcp(CLI::App& bench, const GlobalOptions& global);

}  // namespace vklabel::cli
