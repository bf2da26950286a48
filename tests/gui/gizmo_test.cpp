// The map view's gizmo (gui/gizmo.h), pure geometry: over random cameras and frames, a pixel on a
// handle hits that handle, dragging an arrow keeps the grabbed point under the cursor, and
// dragging a ring turns by the angle between the ring points under the press and the release.
#include <gtest/gtest.h>

#include <random>

#include "gui/gizmo.h"

namespace vklabel {
namespace {

struct ViewAndGizmo {
  gui::ViewCamera camera;
  gui::Gizmo gizmo;
};

// A camera 0.6 to 1.2 m from the centre looking at it from a random direction, and a random frame.
ViewAndGizmo randomSetup(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d centre(u(rng), u(rng), u(rng));
  const Eigen::Vector3d back = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
  const Eigen::Vector3d z = -back, x = z.unitOrthogonal(), y = z.cross(x);
  ViewAndGizmo s;
  s.camera.K = gui::viewIntrinsics(900, 800);
  s.camera.T_world_camera.linear() << x, y, z;
  s.camera.T_world_camera.translation() = centre + back * (0.9 + 0.3 * u(rng));
  std::normal_distribution<double> n;
  const Eigen::Matrix3d axes = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
  s.gizmo = gui::makeGizmo(centre, axes, s.camera);
  return s;
}

Eigen::Vector2d pixel(const gui::ViewCamera& c, const Eigen::Vector3d& w) {
  Eigen::Vector2d p;
  EXPECT_TRUE(c.project(w, &p));
  return p;
}

Eigen::Vector3d ringPoint(const gui::Gizmo& g, int axis, double angle) {
  return g.centre +
         g.ring_m * (std::cos(angle) * g.axes.col((axis + 1) % 3) + std::sin(angle) * g.axes.col((axis + 2) % 3));
}

TEST(Gizmo, SizedInPixelsAndHitsTheHandleUnderThePixel) {
  std::mt19937 rng(11);
  int hits = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const ViewAndGizmo s = randomSetup(rng);
    const gui::Gizmo& g = s.gizmo;
    const Eigen::Vector2d c = pixel(s.camera, g.centre);
    EXPECT_NEAR((pixel(s.camera, g.centre + g.ring_m * s.camera.T_world_camera.linear().col(0)) - c).norm(),
                gui::kGizmoRingPx, 1.0);
    for (int axis = 0; axis < 3; ++axis) {
      // Arrow points near the tip and ring points, unless another handle is drawn as near.
      for (const gui::GizmoHandle h :
           {gui::GizmoHandle{gui::GizmoHandle::Move, axis}, gui::GizmoHandle{gui::GizmoHandle::Turn, axis}}) {
        const Eigen::Vector3d w =
            h.kind == gui::GizmoHandle::Move ? g.centre + 0.9 * g.arrow_m * g.axes.col(axis) : ringPoint(g, axis, 0.7);
        const Eigen::Vector2d p = pixel(s.camera, w);
        if ((p - c).norm() < 25) continue;  // foreshortened into the middle
        const auto hit = gui::hitGizmo(g, s.camera, p);
        ASSERT_TRUE(hit);
        if (*hit == h) ++hits;
      }
    }
    EXPECT_FALSE(gui::hitGizmo(g, s.camera, c + Eigen::Vector2d(gui::kGizmoArrowPx + 30, 0)));
  }
  EXPECT_GT(hits, 200);  // of at most 300: the rest lie on another handle's drawing
}

TEST(Gizmo, ArrowDragKeepsTheGrabbedPointUnderTheCursor) {
  std::mt19937 rng(12);
  int checked = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const ViewAndGizmo s = randomSetup(rng);
    const gui::Gizmo& g = s.gizmo;
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3d a = g.axes.col(axis), grabbed = g.centre + 0.6 * g.arrow_m * a;
      const Eigen::Vector2d from = pixel(s.camera, grabbed), tip = pixel(s.camera, g.centre + g.arrow_m * a);
      if ((tip - pixel(s.camera, g.centre)).norm() < 20) continue;  // the axis points at the camera
      const Eigen::Vector2d to = from + 0.7 * (tip - from);         // along the drawn arrow
      const Eigen::Isometry3d M = gui::dragGizmo(g, s.camera, {gui::GizmoHandle::Move, axis}, from, to);
      EXPECT_LT((M.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
      EXPECT_LT(M.translation().cross(a).norm(), 1e-9);  // along the axis
      EXPECT_LT((pixel(s.camera, M * grabbed) - to).norm(), 1e-3);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(Gizmo, RingDragTurnsAboutTheAxisThroughTheCentre) {
  std::mt19937 rng(13);
  int exact = 0, edge_on = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const ViewAndGizmo s = randomSetup(rng);
    const gui::Gizmo& g = s.gizmo;
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3d a = g.axes.col(axis);
      const Eigen::Vector3d o = s.camera.T_world_camera.translation();
      const double t0 = 0.4, turn = 0.3;
      const Eigen::Vector2d from = pixel(s.camera, ringPoint(g, axis, t0)),
                            to = pixel(s.camera, ringPoint(g, axis, t0 + turn));
      const Eigen::Isometry3d M = gui::dragGizmo(g, s.camera, {gui::GizmoHandle::Turn, axis}, from, to);
      EXPECT_LT((M * g.centre - g.centre).norm(), 1e-9);
      const Eigen::AngleAxisd r(M.linear());
      const double signed_angle = r.angle() * r.axis().dot(a);
      const bool grazing = std::abs(a.dot((ringPoint(g, axis, t0) - o).normalized())) < 0.1 ||
                           std::abs(a.dot((ringPoint(g, axis, t0 + turn) - o).normalized())) < 0.1;
      if (!grazing) {
        EXPECT_NEAR(signed_angle, turn, 1e-9);
        ++exact;
        continue;
      }
      // Rays grazing the ring's plane: a pixel may show two ring points, so the check is on
      // screen: some ring point under the press ends under the release pixel.
      bool follows = false;
      for (int k = 0; k < 3600 && !follows; ++k) {
        const Eigen::Vector3d p = ringPoint(g, axis, 2 * M_PI * k / 3600);
        follows = (pixel(s.camera, p) - from).norm() < 1.5 && (pixel(s.camera, M * p) - to).norm() < 1.5;
      }
      EXPECT_TRUE(follows) << "turned " << signed_angle << " instead of " << turn;
      ++edge_on;
    }
  }
  std::printf("ring drags: %d through the ring's plane, %d nearly edge-on\n", exact, edge_on);
  EXPECT_GT(exact, 500);
  EXPECT_GT(edge_on, 10);
}

// Seen exactly edge-on, a drag along the ring's line still turns it, the grabbed point following.
TEST(Gizmo, EdgeOnRingTurnsAlongItsLine) {
  gui::ViewCamera camera;
  camera.K = gui::viewIntrinsics(900, 800);
  camera.T_world_camera.translation() = Eigen::Vector3d(0, 0, -1);  // looking along +z at the origin
  const gui::Gizmo g = gui::makeGizmo(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), camera);
  // The ring about x lies in the y-z plane: a vertical line on screen. Angles below 0 are the
  // half nearer the camera.
  const double t0 = -0.2, turn = 0.1;
  const Eigen::Vector2d from = pixel(camera, ringPoint(g, 0, t0)), to = pixel(camera, ringPoint(g, 0, t0 + turn));
  const Eigen::Isometry3d M = gui::dragGizmo(g, camera, {gui::GizmoHandle::Turn, 0}, from, to);
  const Eigen::AngleAxisd r(M.linear());
  EXPECT_NEAR(r.angle() * r.axis().x(), turn, 0.005);
}

}  // namespace
}  // namespace vklabel
