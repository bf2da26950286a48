#pragma once
// Each subcommand registers itself on the top-level CLI11 app. Callbacks throw vklabel::Error on
// bad input; main() prints the one-line message and exits with status 1.
#include <CLI/CLI.hpp>
#include <string>

namespace vklabel::cli {

// Options shared by every subcommand (set on the top-level app).
struct GlobalOptions {
  std::string device;  // --device NAME|INDEX; empty = VKLABEL_DEVICE or automatic choice
  bool validation = false;
};

void registerDevices(CLI::App& app, const GlobalOptions& global);
void registerBench(CLI::App& app, const GlobalOptions& global);
void registerInfo(CLI::App& app, const GlobalOptions& global);
void registerConvert(CLI::App& app, const GlobalOptions& global);
void registerEval(CLI::App& app, const GlobalOptions& global);
void registerSynth(CLI::App& app, const GlobalOptions& global);
void registerRender(CLI::App& app, const GlobalOptions& global);
// `bench render`, added to the `bench` subcommand by registerBench.
void registerBenchRender(CLI::App& bench, const GlobalOptions& global);
void registerFuse(CLI::App& app, const GlobalOptions& global);
// `bench fuse`, attached to the bench subcommand.
void registerBenchFuse(CLI::App& bench, const GlobalOptions& global);
// `bench loop`, attached to the bench subcommand.
void registerBenchLoop(CLI::App& bench, const GlobalOptions& global);
void registerAlign(CLI::App& app, const GlobalOptions& global);
// `bench icp`, added to the `bench` subcommand by registerBench.
void registerBenchIcp(CLI::App& bench, const GlobalOptions& global);

}  // namespace vklabel::cli
