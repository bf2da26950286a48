#pragma once
// Pinhole camera model of one RGB-D log. Pixel centres are at integer coordinates:
// a point (x, y, z) in the camera frame (x right, y down, z forward, metres) projects to
// u = fx * x / z + cx, v = fy * y / z + cy, and pixel (0, 0) covers [-0.5, 0.5]^2.
#include <Eigen/Core>

namespace vklabel {

struct Intrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;

  Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }
  // Intrinsics of the image downsampled by 2^level (pixel centres stay at integers).
  Intrinsics scaled(int level) const {
    Intrinsics s = *this;
    const double f = 1.0 / double(1 << level);
    s.width = width >> level;
    s.height = height >> level;
    s.fx = fx * f;
    s.fy = fy * f;
    s.cx = (cx + 0.5) * f - 0.5;
    s.cy = (cy + 0.5) * f - 0.5;
    return s;
  }
};

// Everything a reader needs to turn stored pixels into metric frames.
struct CameraModel {
  Intrinsics intrinsics;
  double depth_units_per_metre = 1000.0;  // stored depth value / this = metres (TUM: 5000)
  double fps = 30.0;                      // used when a log has no timestamps
  // Colour pixel (u, v) sees what depth pixel (u, v) sees (the sensor or the log registered them).
  // False for 7-Scenes, whose colour comes from another camera: what needs colour on the depth's
  // pixels (the colour fit of the alignment) is then off.
  bool color_registered = true;
};

}  // namespace vklabel
