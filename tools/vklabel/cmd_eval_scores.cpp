// vklabel eval poses|labels: object poses of a scene against ground truth (BOP's errors) and label
// images against reference labels (see docs/evaluation.md).
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "core/eval/label_images.h"
#include "core/eval/scene_poses.h"
#include "core/io/files.h"
#include "core/render/label_job.h"
#include "tools/vklabel/eval_scores.h"
#include "tools/vklabel/gpu_options.h"

namespace vklabel::cli {

namespace {

using nlohmann::json;

struct ScoreOptions {
  std::string gt, est, frames, json;
  bool instance = false;  // labels
};

void writeJsonFile(const std::string& path, const json& j) {
  const std::string text = j.dump(2) + "\n";
  io::writeFileAtomic(path, text.data(), text.size());
  std::printf("  json          %s\n", path.c_str());
}

json summaryJson(const eval::ErrorSummary& s) { return {{"count", s.count}, {"mean", s.mean}, {"max", s.max}}; }

json nullable(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

void runPoses(const GlobalOptions& global, const ScoreOptions& o) {
  eval::ScenePoseOptions options;
  options.gt_scene = o.gt;
  options.est_scene = o.est;
  if (!o.frames.empty()) render::parseFrameRange(o.frames, &options.first_frame, &options.end_frame);
  gpu::Context ctx(contextOptions(global));
  const eval::ScenePoseEvaluation r = eval::evaluateScenePoses(ctx, options);
  for (const std::string& w : r.warnings) std::fprintf(stderr, "vklabel: warning: %s\n", w.c_str());

  std::printf("Pose errors (BOP: VSD delta %.0f mm, taus %g..%g of the diameter; MSSD, MSPD; ADD, ADD-S)\n",
              options.vsd.delta * 1000.0, r.taus.front(), r.taus.back());
  std::printf("  ground truth  %s\n  estimate      %s\n  frames        %d:%d (%d)\n", o.gt.c_str(), o.est.c_str(),
              r.first_frame, r.end_frame, r.end_frame - r.first_frame);
  std::printf("  objects matched by instance id: %zu", r.objects.size());
  for (const auto& m : r.missing) std::printf("; missing %s", m.c_str());
  for (const auto& e : r.extra) std::printf("; extra %s", e.c_str());
  std::printf("\n\n  %-24s %4s %5s %9s %9s %9s %9s %8s %7s %8s %9s\n", "object", "inst", "syms", "ADD mm", "ADD-S mm",
              "MSSD mm", "MSPD px", "VSD", "re deg", "te mm", "max MSSD");
  for (const eval::ObjectPoseErrors& e : r.objects) {
    char mspd[16] = "-", vsd[16] = "-";
    if (e.mspd.count) std::snprintf(mspd, sizeof mspd, "%.3f", e.mspd.mean);
    if (e.vsd.count) std::snprintf(vsd, sizeof vsd, "%.4f", e.vsd.mean);
    std::printf("  %-24s %4d %5zu %9.3f %9.3f %9.3f %9s %8s %7.3f %8.3f %9.3f\n", e.object.c_str(), e.instance_id,
                e.symmetry_transforms, e.add.mean * 1000.0, e.add_s.mean * 1000.0, e.mssd.mean * 1000.0, mspd, vsd,
                e.re_deg.mean, e.te.mean * 1000.0, e.mssd.max * 1000.0);
  }
  std::printf("  (means over frames; MSPD and VSD over the frames where the object is in view, VSD also over taus)\n");

  if (o.json.empty()) return;
  json objects = json::array();
  for (const eval::ObjectPoseErrors& e : r.objects) {
    json frames = json::array();
    for (const eval::FramePoseErrors& f : e.frames)
      frames.push_back({{"frame", f.frame}, {"in_view", f.in_view}, {"add_m", f.add}, {"add_s_m", f.add_s},
                        {"mssd_m", f.mssd}, {"mspd_px", nullable(f.mspd)}, {"vsd", f.vsd}, {"re_deg", f.re_deg},
                        {"te_m", f.te}});
    objects.push_back({{"object", e.object}, {"instance_id", e.instance_id}, {"diameter_m", e.diameter},
                       {"symmetry_transforms", e.symmetry_transforms}, {"add_m", summaryJson(e.add)},
                       {"add_s_m", summaryJson(e.add_s)}, {"mssd_m", summaryJson(e.mssd)},
                       {"mspd_px", summaryJson(e.mspd)}, {"vsd", summaryJson(e.vsd)}, {"re_deg", summaryJson(e.re_deg)},
                       {"te_m", summaryJson(e.te)}, {"frames", frames}});
  }
  writeJsonFile(o.json, {{"metric", "poses"}, {"ground_truth", o.gt}, {"estimate", o.est},
                         {"frames", {r.first_frame, r.end_frame}}, {"vsd_delta_m", options.vsd.delta},
                         {"vsd_taus", r.taus}, {"missing", r.missing}, {"extra", r.extra}, {"warnings", r.warnings},
                         {"objects", objects}});
}

json scoresJson(const std::vector<eval::LabelScore>& scores) {
  json out = json::array();
  for (const eval::LabelScore& s : scores)
    out.push_back({{"label", s.label}, {"iou", s.iou}, {"precision", s.precision}, {"recall", s.recall},
                   {"predicted_px", s.predicted}, {"reference_px", s.reference}, {"intersection_px", s.intersection}});
  return out;
}

void runLabels(const ScoreOptions& o) {
  const eval::LabelEvaluation r =
      eval::evaluateLabels(o.est, o.gt, o.instance ? eval::LabelKind::Instance : eval::LabelKind::Class);
  std::printf("Label scores (%s ids; IoU, precision, recall per label)\n", o.instance ? "instance" : "class");
  std::printf("  predicted     %s\n  reference     %s\n  frames        %zu in both", o.est.c_str(), o.gt.c_str(),
              r.frames.size());
  if (!r.only_predicted.empty()) std::printf(", %zu only predicted", r.only_predicted.size());
  if (!r.only_reference.empty()) std::printf(", %zu only in the reference", r.only_reference.size());
  std::printf("\n\n  %6s %8s %10s %8s %12s %12s   %s\n", "label", "IoU", "precision", "recall", "predicted px",
              "reference px", "worst frame (IoU)");
  for (const eval::LabelScore& s : r.overall) {
    const eval::FrameLabelScores* worst = nullptr;
    double worst_iou = 2;
    for (const auto& f : r.frames)
      for (const eval::LabelScore& fs : f.scores)
        if (fs.label == s.label && fs.iou < worst_iou) worst = &f, worst_iou = fs.iou;
    std::printf("  %6d %8.4f %10.4f %8.4f %12zu %12zu   %d (%.4f)\n", s.label, s.iou, s.precision, s.recall,
                s.predicted, s.reference, worst ? worst->frame : -1, worst_iou);
  }
  std::printf("  (overall: pixel counts summed over the frames; per-frame scores in --json)\n");

  if (o.json.empty()) return;
  json frames = json::array();
  for (const auto& f : r.frames)
    frames.push_back({{"frame", f.frame}, {"predicted", f.predicted}, {"reference", f.reference},
                      {"labels", scoresJson(f.scores)}});
  writeJsonFile(o.json, {{"metric", "labels"}, {"kind", o.instance ? "instance" : "class"}, {"predicted", o.est},
                         {"reference", o.gt}, {"overall", scoresJson(r.overall)}, {"frames", frames},
                         {"only_predicted", r.only_predicted}, {"only_reference", r.only_reference}});
}

}  // namespace

void registerEvalScores(CLI::App& eval, const GlobalOptions& global) {
  auto opts = std::make_shared<ScoreOptions>();
  auto* poses = eval.add_subcommand(
      "poses",
      "Object poses of a scene against a ground-truth scene, per object (matched by instance id): ADD, "
      "ADD-S, MSSD, MSPD, VSD (BOP), re/te, with the library's symmetries");
  poses->add_option("GT_SCENE", opts->gt, "Ground-truth scene folder (e.g. from vklabel synth)")->required();
  poses->add_option("EST_SCENE", opts->est, "Scene folder with the estimated objects.yaml (and its trajectory)")
      ->required();
  poses->add_option("--frames", opts->frames, "Log frames A:B (A..B-1), A: or :B; default: all");
  poses->add_option("--json", opts->json, "Write per-frame errors and summaries as JSON");
  poses->callback([&global, opts] { runPoses(global, *opts); });

  auto* labels = eval.add_subcommand(
      "labels",
      "Label images against reference labels: per-label IoU, precision and recall, per frame and overall. "
      "PNGs or folders of them, paired by frame number (NNNNNN-label.png, -class.png, -instance.png, "
      "LabelFusion's _labels.png)");
  labels->add_option("PRED", opts->est, "Predicted (rendered) label PNG or folder")->required();
  labels->add_option("REF", opts->gt, "Reference label PNG or folder (e.g. a YCB-Video -label.png, synth's gt/)")
      ->required();
  labels->add_flag("--instance", opts->instance,
                   "Compare instance ids (NNNNNN-instance.png) instead of class ids (default: class)");
  labels->add_option("--json", opts->json, "Write per-frame and overall scores as JSON");
  labels->callback([opts] { runLabels(*opts); });
}

}  // namespace vklabel::cli
