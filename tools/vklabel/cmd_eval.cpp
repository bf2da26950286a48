// vklabel eval ate|rpe: trajectory accuracy against ground truth, TUM RGB-D benchmark method
// (see docs/evaluation.md); eval poses|labels are in cmd_eval_scores.cpp.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "core/eval/plot.h"
#include "core/eval/trajectory_metrics.h"
#include "core/io/files.h"
#include "core/io/trajectory_io.h"
#include "core/types/error.h"
#include "tools/vklabel/commands.h"
#include "tools/vklabel/eval_scores.h"

namespace vklabel::cli {

namespace {

using nlohmann::json;

struct EvalOptions {
  std::string gt, est, plot, json;
  double max_diff = 0.02;
  double fps = 30.0;
  bool scale = false;     // ate
  double delta = 1.0;     // rpe
  std::string delta_unit = "f";
};

struct Loaded {
  Trajectory traj;
  std::string format;
};

Loaded load(const std::string& path, double fps) {
  const io::TrajectoryFormat f = io::detectTrajectoryFormat(path);
  const char* name = f == io::TrajectoryFormat::Tum           ? "TUM"
                     : f == io::TrajectoryFormat::SevenScenes ? "7-Scenes poses"
                                                              : "Redwood log";
  return {io::readTrajectory(path, fps), name};
}

std::string baseName(const std::string& path) {
  std::filesystem::path p(path);
  if (!p.has_filename()) p = p.parent_path();  // "folder/" names the folder
  return p.filename().string();
}

void printInputs(const EvalOptions& o, const Loaded& gt, const Loaded& est, size_t pairs) {
  std::printf("  ground truth  %s  (%zu poses, %s)\n", o.gt.c_str(), gt.traj.size(), gt.format.c_str());
  std::printf("  estimate      %s  (%zu poses, %s)\n", o.est.c_str(), est.traj.size(), est.format.c_str());
  std::printf("  pairs used    %zu  (|t_gt - t_est| <= %.3f s, each pose used at most once)\n", pairs,
              o.max_diff);
}

void printStats(const char* heading, const eval::ErrorStats& s, bool metres) {
  if (metres)
    std::printf("  %-12s %12s %12s\n", heading, "m", "mm");
  else
    std::printf("  %-12s %12s\n", heading, "deg");
  const std::pair<const char*, double> rows[] = {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
                                                 {"std", s.std},   {"min", s.min},   {"max", s.max}};
  for (const auto& [name, v] : rows) {
    if (metres)
      std::printf("    %-10s %12.6f %12.3f\n", name, v, v * 1000.0);
    else
      std::printf("    %-10s %12.6f\n", name, v);
  }
}

// nlohmann::json writes doubles that round-trip and NaN / infinity as null: never bare inf or nan.
json jsonStats(const eval::ErrorStats& s) {
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean},   {"median", s.median},
          {"std", s.std},     {"min", s.min},   {"max", s.max},     {"sse", s.sse}};
}

void writeJson(const std::string& path, const json& j) {
  const std::string text = j.dump(2) + "\n";
  io::writeFileAtomic(path, text.data(), text.size());
  std::printf("  json          %s\n", path.c_str());
}

// Top view of both trajectories (the estimate moved by `align`) and the given error curve.
void writePlot(const EvalOptions& o, const Loaded& gt, const Loaded& est, const eval::Similarity& align,
               eval::EvaluationPlot plot) {
  for (const auto& p : gt.traj.poses) plot.gt_positions.push_back(p.T_world_camera.translation());
  for (const auto& p : est.traj.poses)
    plot.est_positions.push_back(align.apply(Eigen::Vector3d(p.T_world_camera.translation())));
  eval::writeEvaluationPlot(o.plot, plot);
  std::printf("  plot          %s\n", o.plot.c_str());
}

void runAte(const EvalOptions& o) {
  const Loaded gt = load(o.gt, o.fps), est = load(o.est, o.fps);
  const eval::AteResult r = eval::computeAte(gt.traj, est.traj, {o.max_diff, o.scale});

  std::printf("ATE - absolute trajectory error (TUM RGB-D method: Horn/Umeyama %s alignment)\n",
              o.scale ? "Sim(3)" : "rigid SE(3)");
  printInputs(o, gt, est, r.pairs.size());
  if (o.scale) std::printf("  scale         %.6f\n", r.alignment.scale);
  printStats("translation", r.translation, true);

  if (!o.json.empty()) {
    const auto& R = r.alignment.R;
    const auto& t = r.alignment.t;
    const json rotation = {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}};
    writeJson(o.json, {{"metric", "ate"},
                       {"ground_truth", o.gt},
                       {"estimate", o.est},
                       {"max_diff_s", o.max_diff},
                       {"pairs", r.pairs.size()},
                       {"alignment", {{"rotation", rotation}, {"translation", {t.x(), t.y(), t.z()}},
                                      {"scale", r.alignment.scale}}},
                       {"translation_m", jsonStats(r.translation)}});
  }
  if (!o.plot.empty()) {
    eval::EvaluationPlot plot;
    char title[256];
    std::snprintf(title, sizeof title, "ATE RMSE %.2f MM, MEAN %.2f, MAX %.2f (%zu PAIRS%s)\nEST %s  GT %s",
                  r.translation.rmse * 1000.0, r.translation.mean * 1000.0, r.translation.max * 1000.0,
                  r.pairs.size(), o.scale ? ", SIM3" : "", baseName(o.est).c_str(), baseName(o.gt).c_str());
    plot.title = title;
    plot.error_name = "ATE";
    const double t0 = gt.traj.poses[r.pairs.front().gt].timestamp;
    for (size_t k = 0; k < r.pairs.size(); ++k) {
      plot.times.push_back(gt.traj.poses[r.pairs[k].gt].timestamp - t0);
      plot.errors.push_back(r.errors[k] * 1000.0);
    }
    writePlot(o, gt, est, r.alignment, std::move(plot));
  }
}

void runRpe(const EvalOptions& o) {
  const Loaded gt = load(o.gt, o.fps), est = load(o.est, o.fps);
  const bool frames = o.delta_unit == "f";
  const eval::RpeResult r = eval::computeRpe(
      gt.traj, est.traj, {o.delta, frames ? eval::DeltaUnit::Frames : eval::DeltaUnit::Seconds, o.max_diff});

  std::printf("RPE - relative pose error over %g %s (TUM RGB-D method)\n", o.delta, frames ? "frame(s)" : "s");
  printInputs(o, gt, est, r.pairs.size());
  std::printf("  intervals     %zu\n", r.intervals.size());
  printStats("translation", r.translation, true);
  printStats("rotation", r.rotation_deg, false);

  if (!o.json.empty())
    writeJson(o.json, {{"metric", "rpe"},
                       {"ground_truth", o.gt},
                       {"estimate", o.est},
                       {"delta", o.delta},
                       {"delta_unit", frames ? "f" : "s"},
                       {"max_diff_s", o.max_diff},
                       {"pairs", r.pairs.size()},
                       {"intervals", r.intervals.size()},
                       {"translation_m", jsonStats(r.translation)},
                       {"rotation_deg", jsonStats(r.rotation_deg)}});
  if (!o.plot.empty()) {
    eval::EvaluationPlot plot;
    char title[256];
    std::snprintf(title, sizeof title, "RPE OVER %g %s: RMSE %.2f MM, %.3f DEG (%zu INTERVALS)\nEST %s  GT %s",
                  o.delta, frames ? "FRAMES" : "S", r.translation.rmse * 1000.0, r.rotation_deg.rmse,
                  r.intervals.size(), baseName(o.est).c_str(), baseName(o.gt).c_str());
    plot.title = title;
    plot.error_name = "RPE";
    const double t0 = est.traj.poses[r.pairs.front().est].timestamp;
    for (size_t k = 0; k < r.intervals.size(); ++k) {
      plot.times.push_back(est.traj.poses[r.pairs[r.intervals[k].first].est].timestamp - t0);
      plot.errors.push_back(r.translation_errors[k] * 1000.0);
    }
    // RPE needs no alignment; the top view still shows the estimate rigidly aligned.
    const eval::Similarity align = eval::computeAte(gt.traj, est.traj, {o.max_diff, false}).alignment;
    writePlot(o, gt, est, align, std::move(plot));
  }
}

void addCommon(CLI::App* cmd, EvalOptions& o) {
  cmd->add_option("GT", o.gt,
                  "Ground-truth trajectory: TUM file, Redwood .log or 7-Scenes folder (auto-detected)")
      ->required();
  cmd->add_option("EST", o.est, "Estimated trajectory, any of the same formats")->required();
  cmd->add_option("--max-diff", o.max_diff,
                  "Associate poses whose timestamps differ by at most this many seconds")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--fps", o.fps, "Frame rate that gives timestamps to 7-Scenes and Redwood poses (frame i at i/fps)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--plot", o.plot, "Write a PNG: top view of both trajectories and the error over time");
  cmd->add_option("--json", o.json, "Write the numbers as JSON");
}

}  // namespace

void registerEval(CLI::App& app, const GlobalOptions& global) {
  auto* eval = app.add_subcommand(
      "eval",
      "Accuracy against ground truth: trajectories with the TUM RGB-D benchmark method (ate, rpe; agrees "
      "with evo_ape/evo_rpe), object poses with BOP's errors (poses), label images (labels); see "
      "docs/evaluation.md");
  eval->require_subcommand(1);
  auto opts = std::make_shared<EvalOptions>();

  auto* ate = eval->add_subcommand(
      "ate",
      "Absolute trajectory error: associate poses by time, align the estimate to the ground truth "
      "(least squares, rigid unless --scale), report position error statistics in m and mm");
  addCommon(ate, *opts);
  ate->add_flag("--scale", opts->scale, "Also fit a scale (Sim(3) alignment), for monocular estimates");
  ate->callback([opts] { runAte(*opts); });

  auto* rpe = eval->add_subcommand(
      "rpe",
      "Relative pose error: drift of the motion between poses delta apart, translation (m, mm) and "
      "rotation (deg); no alignment needed");
  addCommon(rpe, *opts);
  rpe->add_option("--delta", opts->delta, "Interval between the two poses compared")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  rpe->add_option("--delta-unit", opts->delta_unit,
                  "f: delta counts associated frames; s: delta is in seconds (closest pose to t + delta)")
      ->capture_default_str()
      ->check(CLI::IsMember({"f", "s"}));
  rpe->callback([opts] { runRpe(*opts); });

  registerEvalScores(*eval, global);
}

}  // namespace vklabel::cli
