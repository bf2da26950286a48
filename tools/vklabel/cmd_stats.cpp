// vklabel stats: what a dataset holds (core/dataset/stats.h, docs/dataset.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "core/dataset/stats.h"
#include "core/io/image_io.h"
#include "tools/vklabel/commands.h"

namespace vklabel::cli {

namespace {
struct StatsOptions {
  std::string dataset, montage, plots;
  bool json = false;
  int montage_images = 12;
};
}  // namespace

void registerStats(CLI::App& app, const GlobalOptions&) {
  auto o = std::make_shared<StatsOptions>();
  CLI::App* sub = app.add_subcommand(
      "stats",
      "Statistics of a BOP dataset (what 'vklabel dataset build' wrote, or a scene's labels/bop): images and visible "
      "instances per split and per object, visibility histograms; optionally a montage of labelled images and bar "
      "charts as PNG.");
  sub->add_option("dataset", o->dataset, "Dataset folder")->required()->check(CLI::ExistingDirectory);
  sub->add_flag("--json", o->json, "Print JSON instead of text");
  sub->add_option("--montage", o->montage, "Write a PNG montage of images with their visible labels here");
  sub->add_option("--montage-images", o->montage_images, "Images in the montage, spread over the dataset")
      ->check(CLI::Range(1, 400));
  sub->add_option("--plots", o->plots, "Write instances_per_object.png and visibility.png into this folder");
  sub->callback([o] {
    const dataset::DatasetStats st = dataset::computeStats(o->dataset);
    std::fputs((o->json ? dataset::statsJson(st) : dataset::statsText(st)).c_str(), stdout);
    if (!o->montage.empty()) {
      io::writePngRgb8(o->montage, dataset::renderMontage(o->dataset, o->montage_images));
      std::fprintf(stderr, "vklabel stats: wrote %s\n", o->montage.c_str());
    }
    if (!o->plots.empty()) {
      dataset::writeStatsPlots(o->plots, st);
      std::fprintf(stderr, "vklabel stats: wrote plots to %s\n", o->plots.c_str());
    }
  });
}

}  // namespace vklabel::cli
