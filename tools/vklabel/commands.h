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
// `bench` and its subcommands (tools/vklabel/bench/bench.h).
void registerBench(CLI::App& app, const GlobalOptions& global);
void registerInfo(CLI::App& app, const GlobalOptions& global);
void registerConvert(CLI::App& app, const GlobalOptions& global);
void registerEval(CLI::App& app, const GlobalOptions& global);
void registerSynth(CLI::App& app, const GlobalOptions& global);
void registerRender(CLI::App& app, const GlobalOptions& global);
void registerFuse(CLI::App& app, const GlobalOptions& global);
void registerScan(CLI::App& app, const GlobalOptions& global);
void registerAlign(CLI::App& app, const GlobalOptions& global);
void registerLibrary(CLI::App& app, const GlobalOptions& global);
void registerRecord(CLI::App& app, const GlobalOptions& global);
void registerMesh(CLI::App& app, const GlobalOptions& global);
void registerDataset(CLI::App& app, const GlobalOptions& global);
void registerBatch(CLI::App& app, const GlobalOptions& global);
void registerStats(CLI::App& app, const GlobalOptions& global);

}  // namespace vklabel::cli
