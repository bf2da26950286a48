#pragma once
// vklabel-annotate without a window: wires the Document (the scene, its objects and their undo),
// the Tools (the editing state machine over it), the Views (map and mesh side view, their cameras
// and the layout) and the LabelReview, and dispatches input in window coordinates to them. The
// window (gui/window.cpp) and replays (gui/replay.h) drive it; the tests drive it headless.
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "core/gpu/context.h"
#include "gui/annotator_options.h"
#include "gui/document.h"
#include "gui/label_review.h"
#include "gui/status_line.h"
#include "gui/tools.h"
#include "gui/views.h"

namespace vklabel::gui {

class Annotator {
 public:
  Annotator(const gpu::Context& ctx, const std::string& scene_folder, const AnnotatorOptions& options = {});

  // --- input (window coordinates) ---
  void resize(int width, int height);
  void click(double x, double y);  // left click: the active tool, or select a placed object
  // Left button: a press on the gizmo drags it (the object follows; one undoable move on
  // release); otherwise a press and release in about the same place is a click.
  void mouseDown(double x, double y);
  void mouseMove(double x, double y);
  void mouseUp(double x, double y);
  void drag(double dx, double dy, int button, double x, double y);  // 1 = orbit, 2 = pan (right, middle)
  void scroll(double x, double y, double steps);
  // Named keys (docs/gui.md): "T", "1", "3", "Enter", "R", "U", "Delete", "N", "I", "Left", ...
  void key(const std::string& name);

  void renderViews() { views_.render(); }

  // --- the parts, for the panel, replays and tests ---
  Document& document() { return document_; }
  const Document& document() const { return document_; }
  Tools& tools() { return tools_; }
  const Tools& tools() const { return tools_; }
  Views& views() { return views_; }
  const Views& views() const { return views_; }
  LabelReview& review() { return review_; }
  const LabelReview& review() const { return review_; }
  const std::string& status() const { return status_.text(); }
  const AnnotatorOptions& options() const { return options_; }
  bool showHelp() const { return show_help_; }
  void toggleHelp() { show_help_ = !show_help_; }

 private:
  AnnotatorOptions options_;
  StatusLine status_;
  Document document_;
  Tools tools_;
  LabelReview review_;
  Views views_;
  std::optional<Eigen::Vector2d> press_;  // window pixel of a left press off the gizmo
  bool show_help_ = false;
};

}  // namespace vklabel::gui
