#include "gui/tools.h"

#include <cmath>
#include <cstdio>

#include "core/align/color_refine.h"
#include "core/align/one_click.h"
#include "core/align/table.h"
#include "core/types/error.h"

namespace vklabel::gui {

Tools::Tools(Document& document, StatusLine& status, std::function<void()> tool_changed)
    : document_(document), status_(status), tool_changed_(std::move(tool_changed)) {
  if (!document_.library().empty()) chosen_ = document_.library().objects().front().name;
}

void Tools::setTool(Tool tool) {
  tool_ = tool;
  scene_clicks_.clear();
  model_clicks_.clear();
  proposal_.reset();
  proposal_moves_.clear();
  drag_.reset();
  if (tool_changed_) tool_changed_();
  static const char* kHints[] = {"", "click a table point in the map",
                                 "click 3 points on the object, then the same 3 on the mesh",
                                 "click the object once in the map"};
  if (tool != Tool::None)
    status_.set(std::string(kHints[int(tool)]) + (tool == Tool::Table ? "" : " (" + chosen_ + ")"));
}

void Tools::chooseObject(const std::string& name) {
  document_.library().get(name);  // throws naming the known objects
  chosen_ = name;
  if (tool_ == Tool::ThreeClick || tool_ == Tool::OneClick) setTool(tool_);
  status_.set("object " + name);
}

std::optional<Eigen::Vector3d> Tools::clickMap(const Pick& pick) {
  if (!pick.hit) {
    status_.set("nothing under the click");
    return std::nullopt;
  }
  try {
    if (tool_ == Tool::Table) {
      const align::TablePlane t = align::fitTablePlane(document_.cloud(), pick.point);
      document_.setTable(t.T_world_table);
      tool_ = Tool::None;
      char buf[160];
      std::snprintf(buf, sizeof(buf), "table: %zu of %zu points within 2 cm, RMS %.2f mm (saved)", t.inliers,
                    t.region, t.rms_m * 1000);
      status_.set(buf);
      return t.normal;
    }
    if (tool_ == Tool::OneClick) {
      const align::OneClickResult r = align::alignOneClick(document_.target(), document_.model(chosen_), pick.point);
      if (!r.sure) {
        std::string colour;
        // Near ties: the outlines in the colour images may settle them.
        if (!r.rivals.empty() && r.best.quality.passed) {
          const align::ColorSettlement c =
              align::settleByColor(document_.scene(), document_.library(), *document_.mesh(chosen_),
                                   document_.target(), document_.model(chosen_), r.answers(), {});
          if (c.settled) {
            propose(c.answer.pose, "1-click", "near tie settled by colour: " + c.note + "; colour fit: " + c.answer.note);
            return std::nullopt;
          }
          colour = "; " + c.note;
        }
        propose(r.best, "1-click", "unsure: " + r.reason + colour + " (accept anyway, nudge, or use 3 clicks)");
        return std::nullopt;
      }
      std::string note;
      const align::PoseFit fit = polishByColor(r.best, note);
      propose(fit, "1-click", note);
      return std::nullopt;
    }
    if (tool_ == Tool::ThreeClick) {
      if (scene_clicks_.size() >= 3) {
        status_.set("3 scene points already; click the mesh, or R");
      } else {
        scene_clicks_.push_back(pick.point);
        runThreeClick();
      }
      return std::nullopt;
    }
  } catch (const Error& e) {
    status_.set(std::string("failed: ") + e.what());
    return std::nullopt;
  }
  // No tool: a click on a placed object selects it.
  if (pick.mesh >= 0 && size_t(pick.mesh) < document_.objects().size()) {
    selectInstance(document_.objects()[size_t(pick.mesh)].instance_id);
    return std::nullopt;
  }
  selected_ = 0;
  return std::nullopt;
}

void Tools::clickMesh(const Pick& pick) {
  if (!pick.hit) return status_.set("no mesh surface under the click");
  if (model_clicks_.size() >= 3) return status_.set("3 mesh points already; R to start again");
  model_clicks_.push_back(pick.point);
  runThreeClick();
}

void Tools::runThreeClick() {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%zu of 3 scene points, %zu of 3 mesh points", scene_clicks_.size(),
                model_clicks_.size());
  if (scene_clicks_.size() < 3 || model_clicks_.size() < 3) return status_.set(buf);
  try {
    double landmark_rms = 0;
    const align::PoseFit fit = align::alignThreePoint(document_.target(), document_.model(chosen_), scene_clicks_,
                                                      model_clicks_, {}, &landmark_rms);
    std::snprintf(buf, sizeof(buf), "landmark residual %.1f mm", landmark_rms * 1000);
    std::string note = buf;
    const align::PoseFit polished = polishByColor(fit, note);
    propose(polished, "3-point", note);
  } catch (const Error& e) {
    status_.set(std::string("failed: ") + e.what() + " (U removes the last click, R starts again)");
  }
}

align::PoseFit Tools::polishByColor(const align::PoseFit& fit, std::string& note) {
  const align::ColorRefinement r = align::refineByColor(document_.scene(), document_.library(),
                                                        *document_.mesh(chosen_), document_.target(),
                                                        document_.model(chosen_), fit, {});
  note += (note.empty() ? "" : "; ") + std::string("colour fit: ") + r.note;
  return r.pose;
}

void Tools::propose(const align::PoseFit& fit, const std::string& method, const std::string& note) {
  proposal_ = Proposal{fit, method, note};
  proposal_moves_.clear();
  char buf[200];
  std::snprintf(buf, sizeof(buf), "%s: RMSE %.2f mm, inliers %.1f %%, overlap %.1f %% -> %s. Enter accepts, R retries",
                method.c_str(), fit.quality.rmse_m * 1000, 100 * fit.quality.inlier_fraction,
                100 * fit.quality.overlap, fit.quality.passed ? "pass" : "FAIL");
  status_.set(std::string(buf) + (note.empty() ? "" : "; " + note));
}

void Tools::accept() {
  if (!proposal_) return status_.set("nothing to accept");
  const ObjectInstance p = document_.addObject(chosen_, proposal_->fit, proposal_->method);
  selected_ = p.instance_id;
  setTool(Tool::None);
  status_.set("accepted instance " + std::to_string(p.instance_id) + " (" + p.object +
              "), saved to " + document_.scene().files.objects);
}

void Tools::retry() {
  setTool(tool_);
  status_.set("cleared; click again");
}

void Tools::undo() {
  if (!model_clicks_.empty() && !proposal_) {
    model_clicks_.pop_back();
    return status_.set("removed the last mesh point");
  }
  if (!scene_clicks_.empty() && !proposal_) {
    scene_clicks_.pop_back();
    return status_.set("removed the last scene point");
  }
  if (proposal_ && !proposal_moves_.empty()) {
    proposal_->fit.T_world_object = proposal_moves_.back();
    proposal_moves_.pop_back();
    return status_.set("undid the last move of the proposal");
  }
  if (proposal_) {
    proposal_.reset();
    if (!model_clicks_.empty()) model_clicks_.pop_back();
    return status_.set("proposal discarded");
  }
  if (!document_.undo()) return status_.set("nothing to undo");
  // The selection stays when the undone step kept its object (a move, a rename).
  if (!document_.object(selected_)) selected_ = 0;
  status_.set("undone (saved)");
}

std::optional<Tools::EditTarget> Tools::editTarget() const {
  if (proposal_) return EditTarget{proposal_->fit.T_world_object, chosen_};
  if (tool_ != Tool::None) return std::nullopt;
  if (const ObjectInstance* o = document_.object(selected_))
    return EditTarget{o->T_world_object, o->object};
  return std::nullopt;
}

Eigen::Matrix3d Tools::frameAxes() const {
  const auto& T_world_table = document_.scene().T_world_table;
  return T_world_table ? T_world_table->linear() : Eigen::Matrix3d(Eigen::Matrix3d::Identity());
}

void Tools::moveTarget(const Eigen::Isometry3d& motion) {
  const std::optional<EditTarget> t = editTarget();
  if (!t) return status_.set("no proposal or selected object to move");
  const Eigen::Vector3d c = t->T_world_object * document_.model(t->object).centroid;
  char buf[96];
  std::snprintf(buf, sizeof(buf), "moved %.1f mm, turned %.1f deg", (motion * c - c).norm() * 1000,
                Eigen::AngleAxisd(motion.linear()).angle() * 180 / M_PI);
  if (proposal_) {
    proposal_moves_.push_back(proposal_->fit.T_world_object);
    proposal_->fit.T_world_object = motion * proposal_->fit.T_world_object;
    return status_.set(std::string("proposal ") + buf + "; I re-runs ICP from here, Enter accepts, U undoes");
  }
  // The stored fit described the pose before; the objects list shows '-' until ICP runs again.
  document_.setPose(selected_, motion * t->T_world_object, std::nullopt);
  status_.set("instance " + std::to_string(selected_) + " " + buf + " (saved; I re-runs ICP, U undoes)");
}

void Tools::nudge(const Eigen::Vector3d& table_translation_m, double table_yaw_rad) {
  const std::optional<EditTarget> t = editTarget();
  if (!t) return status_.set("no proposal or selected object to nudge");
  const Eigen::Matrix3d R_wt = frameAxes();
  // Turn about the object's own vertical axis through its centroid, move in the table frame.
  const Eigen::Vector3d c = t->T_world_object * document_.model(t->object).centroid;
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  M.linear() = Eigen::AngleAxisd(table_yaw_rad, R_wt.col(2)).toRotationMatrix();
  M.translation() = c - M.linear() * c + R_wt * table_translation_m;
  moveTarget(M);
}

void Tools::rerunIcp() {
  const std::optional<EditTarget> t = editTarget();
  if (!t) return status_.set("no proposal or selected object to refine");
  try {
    const align::PoseFit fit = align::refinePose(document_.target(), document_.model(t->object), t->T_world_object);
    if (proposal_) {
      // U after I goes back to the pose ICP started from.
      std::vector<Eigen::Isometry3d> moves = std::move(proposal_moves_);
      moves.push_back(proposal_->fit.T_world_object);
      propose(fit, proposal_->method, "refined from the moved pose");
      proposal_moves_ = std::move(moves);
      return;
    }
    const align::FitQuality& q = fit.quality;
    document_.setPose(selected_, fit.T_world_object,
                      FitStats{q.rmse_m, q.inlier_fraction, q.overlap, q.passed, "ICP"});
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "instance %d refined by ICP: RMSE %.2f mm, inliers %.1f %%, overlap %.1f %% -> %s (saved; U undoes)",
                  selected_, q.rmse_m * 1000, 100 * q.inlier_fraction, 100 * q.overlap, q.passed ? "pass" : "FAIL");
    status_.set(buf);
  } catch (const Error& e) {
    status_.set(std::string("ICP failed: ") + e.what());
  }
}

void Tools::selectInstance(int instance_id) {
  selected_ = instance_id;
  if (const ObjectInstance* o = document_.object(instance_id))
    status_.set("selected instance " + std::to_string(instance_id) + " (" + o->object + ")");
}

void Tools::deleteSelected() {
  if (!selected_) return status_.set("select an object first");
  const ObjectInstance p = document_.removeObject(selected_);
  selected_ = 0;
  status_.set("deleted instance " + std::to_string(p.instance_id) + " (saved; U undoes)");
}

void Tools::renameSelected() {
  if (!selected_ || chosen_.empty())
    return status_.set("select an object and choose the new object in the library");
  const ObjectClass& object = document_.library().get(chosen_);
  document_.setObject(selected_, object);
  status_.set("instance " + std::to_string(selected_) + " is now " + object.name + " (saved)");
}

void Tools::save() {
  document_.save();
  status_.set("saved " + std::to_string(document_.objects().size()) + " objects to " +
              document_.scene().files.objects);
}

std::optional<Gizmo> Tools::gizmo(const ViewCamera& map_camera) const {
  const std::optional<EditTarget> t = editTarget();
  if (!t) return std::nullopt;
  const Eigen::Isometry3d T = drag_ ? drag_->motion * t->T_world_object : t->T_world_object;
  return makeGizmo(T * document_.model(t->object).centroid, frameAxes(), map_camera);
}

bool Tools::grabGizmo(const ViewCamera& map_camera, const Eigen::Vector2d& px) {
  const std::optional<Gizmo> g = gizmo(map_camera);
  if (!g) return false;
  const std::optional<GizmoHandle> handle = hitGizmo(*g, map_camera, px);
  if (!handle) return false;
  drag_ = GizmoDrag{*g, *handle, px};
  return true;
}

void Tools::moveGizmo(const ViewCamera& map_camera, const Eigen::Vector2d& px) {
  if (drag_) drag_->motion = dragGizmo(drag_->gizmo, map_camera, drag_->handle, drag_->from, px);
}

bool Tools::releaseGizmo(const ViewCamera& map_camera, const Eigen::Vector2d& px) {
  if (!drag_) return false;
  moveGizmo(map_camera, px);
  const Eigen::Isometry3d motion = drag_->motion;
  drag_.reset();
  if (!motion.isApprox(Eigen::Isometry3d::Identity())) moveTarget(motion);
  return true;
}

}  // namespace vklabel::gui
