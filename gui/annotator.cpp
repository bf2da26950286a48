#include "gui/annotator.h"

#include <cmath>

namespace vklabel::gui {

Annotator::Annotator(const gpu::Context& ctx, const std::string& scene_folder, const AnnotatorOptions& options)
    : options_(options),
      document_(scene_folder, options_.cloud),
      tools_(document_, status_, [this] { views_.toolChanged(); }),
      review_(ctx, document_),
      views_(ctx, document_, tools_, review_, status_, options_) {
  status_.set("scene " + document_.scene().folder + ": " + std::to_string(document_.cloud().size()) + " points, " +
              std::to_string(document_.objects().size()) + " objects; press H for help");
}

void Annotator::resize(int width, int height) { views_.resize(width, height); }

void Annotator::click(double x, double y) {
  if (views_.reviewing()) return;
  const Layout& l = views_.layout();
  if (l.map.contains(x, y) && views_.mapView()) {
    const Pick pick = views_.mapView()->pick(int(x) - l.map.x, int(y) - l.map.y);
    if (const std::optional<Eigen::Vector3d> table_normal = tools_.clickMap(pick)) views_.setMapUp(*table_normal);
  } else if (l.mesh_visible && l.mesh.contains(x, y) && views_.meshView()) {
    tools_.clickMesh(views_.meshView()->pick(int(x) - l.mesh.x, int(y) - l.mesh.y));
  }
}

void Annotator::mouseDown(double x, double y) {
  press_.reset();
  const Rect& map = views_.layout().map;
  if (!views_.reviewing() && map.contains(x, y) &&
      tools_.grabGizmo(views_.mapCamera(), Eigen::Vector2d(x - map.x, y - map.y)))
    return;
  press_ = Eigen::Vector2d(x, y);
}

void Annotator::mouseMove(double x, double y) {
  const Rect& map = views_.layout().map;
  tools_.moveGizmo(views_.mapCamera(), Eigen::Vector2d(x - map.x, y - map.y));
}

void Annotator::mouseUp(double x, double y) {
  const Rect& map = views_.layout().map;
  if (tools_.releaseGizmo(views_.mapCamera(), Eigen::Vector2d(x - map.x, y - map.y))) return;
  if (press_ && (Eigen::Vector2d(x, y) - *press_).norm() < 4) click(x, y);
  press_.reset();
}

void Annotator::drag(double dx, double dy, int button, double x, double y) { views_.drag(dx, dy, button, x, y); }

void Annotator::scroll(double x, double y, double steps) { views_.scroll(x, y, steps); }

void Annotator::key(const std::string& k) {
  const double s = options_.nudge_m, a = options_.nudge_deg * M_PI / 180.0;
  if (k == "T") return tools_.setTool(Tool::Table);
  if (k == "3") return tools_.setTool(Tool::ThreeClick);
  if (k == "1") return tools_.setTool(Tool::OneClick);
  if (k == "Escape") return tools_.setTool(Tool::None);
  if (k == "Enter") return tools_.accept();
  if (k == "R") return tools_.retry();
  if (k == "U" || k == "Ctrl+Z") return tools_.undo();
  if (k == "I") return tools_.rerunIcp();
  if (k == "Delete") return tools_.deleteSelected();
  if (k == "N") return tools_.renameSelected();
  if (k == "S") return tools_.save();
  if (k == "M") return views_.cycleColorMode();
  if (k == "H" || k == "F1") return toggleHelp();
  if (k == "V") return views_.setReview(!views_.reviewing());
  if (k == "[") return review_.setFrame(review_.frame() - 1);
  if (k == "]") return review_.setFrame(review_.frame() + 1);
  if (k == "Left") return tools_.nudge({-s, 0, 0}, 0);
  if (k == "Right") return tools_.nudge({s, 0, 0}, 0);
  if (k == "Up") return tools_.nudge({0, s, 0}, 0);
  if (k == "Down") return tools_.nudge({0, -s, 0}, 0);
  if (k == "PageUp") return tools_.nudge({0, 0, s}, 0);
  if (k == "PageDown") return tools_.nudge({0, 0, -s}, 0);
  if (k == "Q") return tools_.nudge({0, 0, 0}, a);
  if (k == "E") return tools_.nudge({0, 0, 0}, -a);
}

}  // namespace vklabel::gui
