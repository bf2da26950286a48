#pragma once
// Image pixels to world points (`vklabel align SCENE pick`, and the --pixel options of table,
// 3point and 1click): what a click on a log image means in the scene, so alignment can be
// scripted from images. The depth at a pixel is the median of the valid depths in a small window
// around it: one sensor dropout or a flying pixel at an edge does not move the point.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/types/frame.h"

namespace vklabel::scene {
struct Scene;
}

namespace vklabel::align {

struct PickOptions {
  int window_radius_px = 2;  // the median is over (2r+1)^2 pixels around the pixel
  double min_depth_m = 0.1;  // depths outside [min, max] are invalid (as in DepthCloudOptions)
  double max_depth_m = 10.0;
};

struct PixelPick {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // as given (pixel centres at integers)
  double depth_m = 0.0;                             // median of the window's valid depths
  int valid_depths = 0;                             // pixels of the window with valid depth
  Eigen::Vector3d p_camera = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
};

// Back-projects one pixel of `frame` (docs/conventions.md) at the window's median depth and maps
// it with T_world_camera. Throws naming the frame and pixel when the pixel is outside the image or
// its window has no valid depth; the latter names the nearest pixel that has depth.
PixelPick pickPixel(const Frame& frame, const Eigen::Isometry3d& T_world_camera, const Eigen::Vector2d& pixel,
                    const PickOptions& options = {});

// The same for pixels of log frame `frame_index` of a scene, posed by the scene's trajectory
// (frame 0 is the world frame when the scene has none yet).
std::vector<PixelPick> pickScenePixels(const scene::Scene& scene, int frame_index,
                                       const std::vector<Eigen::Vector2d>& pixels, const PickOptions& options = {});

// "u,v" (commas or spaces) as a pixel; `what` names the option in errors.
Eigen::Vector2d parsePixel(const std::string& text, const std::string& what);
// "u,v;u,v;..." as pixels.
std::vector<Eigen::Vector2d> parsePixels(const std::string& text, const std::string& what);
// "x,y,z" as a world point (metres), and "x,y,z;x,y,z;..." as points, the same way.
Eigen::Vector3d parsePoint(const std::string& text, const std::string& what);
std::vector<Eigen::Vector3d> parsePoints(const std::string& text, const std::string& what);

}  // namespace vklabel::align
