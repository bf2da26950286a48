#pragma once
// The translate/rotate gizmo of the map view, on the proposal or the selected placed object: three
// arrows along the axes of a frame (the table frame when there is one, else the world's), dragged
// to move the object along that axis, and three rings about them, dragged to turn it about that
// axis through its centroid. Sized in screen pixels. Geometry on a ViewCamera only (view pixels,
// pixel centres at integers), so hit tests and drags are testable without a window.
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "gui/view_renderer.h"

namespace vklabel::gui {

// On screen at the centre's depth: arrows from 20 % to 100 % of kGizmoArrowPx (the middle stays
// free to see the object), rings of kGizmoRingPx radius; a press within kGizmoGrabPx grabs.
constexpr double kGizmoArrowPx = 90.0, kGizmoRingPx = 60.0, kGizmoGrabPx = 8.0;

struct Gizmo {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();    // world
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: the frame's x, y, z in world
  double arrow_m = 0.1, ring_m = 0.07;                 // world lengths at the centre
};

Gizmo makeGizmo(const Eigen::Vector3d& centre, const Eigen::Matrix3d& axes, const ViewCamera& camera);

struct GizmoHandle {
  enum Kind { Move, Turn } kind = Move;
  int axis = 0;  // column of Gizmo::axes
  bool operator==(const GizmoHandle&) const = default;
};

// The handle drawn nearest view pixel `px`, if within kGizmoGrabPx.
std::optional<GizmoHandle> hitGizmo(const Gizmo& gizmo, const ViewCamera& camera, const Eigen::Vector2d& px);

// The world motion M of dragging `handle` from view pixel `from` to `to` (new pose = M * pose).
// Move: along the axis by how far the axis point nearest the pixel's ray moved, so the grabbed
// point stays under the cursor. Turn: about the axis through the centre by the angle between where
// the two rays meet the ring's plane; where that plane is seen nearly edge-on, between the ring
// points drawn nearest the two pixels (under the press the one nearer the camera). Identity for a
// move along an axis that points at the camera.
Eigen::Isometry3d dragGizmo(const Gizmo& gizmo, const ViewCamera& camera, const GizmoHandle& handle,
                            const Eigen::Vector2d& from, const Eigen::Vector2d& to);

// What to draw: x red, y green, z blue, `active` yellow.
std::vector<Lines> gizmoLines(const Gizmo& gizmo, const std::optional<GizmoHandle>& active);

}  // namespace vklabel::gui
