// vklabel dataset build: many rendered scenes into one BOP / COCO / LabelFusion dataset
// (core/dataset/dataset_job.h, docs/dataset.md).
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "core/dataset/dataset_job.h"
#include "tools/vklabel/commands.h"
#include "tools/vklabel/gpu_options.h"

namespace vklabel::cli {

namespace {
struct DatasetCommandOptions {
  dataset::DatasetJobOptions job;
  bool no_render = false;
};

const char* outcomeName(dataset::SceneOutcome o) {
  switch (o) {
    case dataset::SceneOutcome::Kept: return "complete, kept";
    case dataset::SceneOutcome::Added: return "added";
    case dataset::SceneOutcome::Replaced: return "replaced (its labels changed or files were missing)";
  }
  return "?";
}
}  // namespace

void registerDataset(CLI::App& app, const GlobalOptions& global) {
  CLI::App* top = app.add_subcommand("dataset", "Datasets made of many scenes (docs/dataset.md)");
  top->require_subcommand(1);
  auto o = std::make_shared<DatasetCommandOptions>();
  CLI::App* sub = top->add_subcommand(
      "build",
      "Merge the scenes of a manifest (YAML: scenes with path, split, name) into one dataset: BOP scenewise with "
      "scene ids by manifest order, one COCO file per split, LabelFusion's layout per log. Frames a scene has not "
      "rendered yet are rendered first. Re-running adds what is missing.");
  sub->add_option("manifest", o->job.manifest, "Manifest file (docs/dataset.md)")->required();
  sub->add_option("-o,--out", o->job.out_dir, "Dataset folder (default: the manifest's 'output:')");
  sub->add_flag("--no-render", o->no_render,
                "Use the scenes' labels as rendered; refuse a scene whose labels are missing or incomplete");
  sub->add_option("--jobs", o->job.render.jobs, "PNG encoding threads of the renders (default: hardware threads)")
      ->check(CLI::Range(1, 256));
  sub->add_option("--batch", o->job.render.batch, "Frames per GPU submission of the renders")->check(CLI::Range(1, 256));
  sub->callback([&global, o] {
    o->job.render_missing = !o->no_render;
    std::optional<gpu::Context> ctx;
    auto gpu = [&]() -> const gpu::Context& {
      if (!ctx) ctx.emplace(contextOptions(global));
      return *ctx;
    };
    dataset::DatasetJobObserver observer;
    observer.warning = [](const std::string& w) { std::fprintf(stderr, "vklabel dataset: warning: %s\n", w.c_str()); };
    observer.render.warning = [](const std::string& w) {
      std::fprintf(stderr, "vklabel dataset: render warning: %s\n", w.c_str());
    };
    auto rendering = std::make_shared<std::string>();
    observer.rendering = [rendering](const dataset::ManifestScene& s) { *rendering = s.name; };
    observer.render.start = [rendering](const render::LabelJobProgress& p) {
      if (p.todo > 0) std::fprintf(stderr, "  scene %s: rendering %d missing frames\n", rendering->c_str(), p.todo);
    };
    observer.scene = [](const dataset::ManifestScene& s, int id, dataset::SceneOutcome outcome, int images) {
      std::fprintf(stderr, "  scene %06d %-5s %s: %d images, %s\n", id, s.split.c_str(), s.name.c_str(), images,
                   outcomeName(outcome));
    };
    const auto r = dataset::buildDataset(o->job, gpu, observer);
    for (const auto& s : r.splits)
      std::printf("%s: %d scenes, %d images, %d annotations (coco_%s.json)\n", s.split.c_str(), s.scenes, s.images,
                  s.annotations, s.split.c_str());
    std::printf("wrote %s: %d scenes added, %d replaced, %d kept; %d objects; %d frames rendered\n", r.out_dir.c_str(),
                r.added, r.replaced, r.kept, r.objects, r.rendered_frames);
  });
}

}  // namespace vklabel::cli
