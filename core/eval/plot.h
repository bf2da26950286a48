#pragma once
// A one-page PNG picture of an evaluation: top view of both trajectories, and the error over
// time below it. Text is drawn with a built-in 5x7 bitmap font (upper case, digits, . - : etc.).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/types/image.h"

namespace vklabel::eval {

struct EvaluationPlot {
  std::string title;                           // first line of the picture
  std::vector<Eigen::Vector3d> gt_positions;   // ground-truth camera positions, metres
  std::vector<Eigen::Vector3d> est_positions;  // estimate positions already in the GT frame
  std::vector<double> times;                   // error curve abscissa, seconds
  std::vector<double> errors;                  // error curve values, in `error_unit`
  std::string error_name = "ERROR";            // e.g. "ATE", "RPE"
  std::string error_unit = "MM";
};

// The top view shows the two axes along which the ground truth spreads most, at equal scale.
ImageRgb8 renderEvaluationPlot(const EvaluationPlot& plot, int width = 1000, int height = 900);
// Renders and writes a PNG; throws vklabel::Error when it cannot be written.
void writeEvaluationPlot(const std::string& path, const EvaluationPlot& plot);

// A bar chart: one bar per label (dataset statistics: instances per object, visibility).
struct BarChart {
  std::string title;
  std::vector<std::string> labels;  // under each bar, read bottom to top
  std::vector<double> values;
  std::string y_name = "COUNT";
};
ImageRgb8 renderBarChart(const BarChart& chart, int width = 1000, int height = 600);
void writeBarChart(const std::string& path, const BarChart& chart);

}  // namespace vklabel::eval
