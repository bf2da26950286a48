#pragma once
// The editing tools of vklabel-annotate, a state machine over the Document: the active tool (the
// table click, 3 points in the map and on the mesh, the 1-click search) with its clicks and its
// proposal, the selected placed object, and the gizmo drag. A proposal is moved, refined and
// undone here, in memory; accepting it, and every change to a placed object, is a Document edit
// (saved at once). The gizmo, the nudges and ICP act on the proposal, else (no tool active) on the
// selected placed object. Clicks arrive as what the views' pick targets hold under them, the gizmo
// in the map view's pixels, so every tool runs without a window.
#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/align/refine.h"
#include "gui/document.h"
#include "gui/gizmo.h"
#include "gui/status_line.h"
#include "gui/view_renderer.h"

namespace vklabel::gui {

enum class Tool { None, Table, ThreeClick, OneClick };

// A pose the tools found, shown until it is accepted or discarded.
struct Proposal {
  align::PoseFit fit;
  std::string method;
  std::string note;  // e.g. why 1-click is unsure
};

// A gizmo handle held by the left button.
struct GizmoDrag {
  Gizmo gizmo;  // as at the press
  GizmoHandle handle;
  Eigen::Vector2d from;  // map view pixel of the press
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();  // so far (world, new pose = motion * pose)
};

class Tools {
 public:
  // tool_changed runs whenever the tool is set (the views follow it: the mesh side view).
  Tools(Document& document, StatusLine& status, std::function<void()> tool_changed);

  Tool tool() const { return tool_; }
  const std::string& chosenObject() const { return chosen_; }  // library entry for the next alignment
  int selected() const { return selected_; }                    // instance id, 0 = none
  const std::vector<Eigen::Vector3d>& sceneClicks() const { return scene_clicks_; }  // world
  const std::vector<Eigen::Vector3d>& modelClicks() const { return model_clicks_; }  // model frame
  const std::optional<Proposal>& proposal() const { return proposal_; }
  const std::optional<GizmoDrag>& gizmoDrag() const { return drag_; }

  void setTool(Tool tool);  // clears the clicks and the proposal
  void chooseObject(const std::string& name);
  // A left click in the map view: the active tool's, else the selection of the placed object hit
  // (pick.mesh: its index in the document's objects). Returns the table normal when the click
  // fitted the table.
  std::optional<Eigen::Vector3d> clickMap(const Pick& pick);
  void clickMesh(const Pick& pick);  // a left click in the mesh side view (3 points)
  void accept();
  void retry();
  // Pending clicks first, one at a time; then the proposal's moves and the proposal; then the
  // document's edits.
  void undo();

  void rerunIcp();
  void nudge(const Eigen::Vector3d& table_translation_m, double table_yaw_rad);
  void moveTarget(const Eigen::Isometry3d& motion);  // new pose = motion * pose (world)
  void selectInstance(int instance_id);
  void deleteSelected();
  void renameSelected();  // the selected instance becomes the chosen library object (pose kept)
  void save();

  // The gizmo on what moveTarget moves, at its centroid, along the table frame's axes (the world's
  // without a table frame), in the map camera's pixels; none when there is nothing to move.
  std::optional<Gizmo> gizmo(const ViewCamera& map_camera) const;
  bool grabGizmo(const ViewCamera& map_camera, const Eigen::Vector2d& px);  // true: a handle is held
  void moveGizmo(const ViewCamera& map_camera, const Eigen::Vector2d& px);
  // Ends a drag as one move (one undo step); false when no handle was held.
  bool releaseGizmo(const ViewCamera& map_camera, const Eigen::Vector2d& px);

 private:
  struct EditTarget {
    Eigen::Isometry3d T_world_object;
    std::string object;  // library name
  };
  std::optional<EditTarget> editTarget() const;
  Eigen::Matrix3d frameAxes() const;
  void propose(const align::PoseFit& fit, const std::string& method, const std::string& note);
  // `fit` of the chosen object polished by the log's colour (align::refineByColor, as `vklabel
  // align` does); what the polish did is appended to `note`.
  align::PoseFit polishByColor(const align::PoseFit& fit, std::string& note);
  void runThreeClick();

  Document& document_;
  StatusLine& status_;
  std::function<void()> tool_changed_;
  Tool tool_ = Tool::None;
  std::string chosen_;
  std::vector<Eigen::Vector3d> scene_clicks_, model_clicks_;
  std::optional<Proposal> proposal_;
  std::vector<Eigen::Isometry3d> proposal_moves_;  // the proposal's poses before each move, for undo
  int selected_ = 0;
  std::optional<GizmoDrag> drag_;
};

}  // namespace vklabel::gui
