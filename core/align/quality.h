#pragma once
// How good is a pose? Residuals of the scene points it should explain, and the overlap: the share
// of the model surface the cameras must have measured (facing a camera, not hidden behind the
// model itself or other scene surface, along a ray on which the scene has data) that the scene
// supports. The overlap catches what residuals cannot: a box turned by 90 degrees explains the one
// face it still touches perfectly, but leaves faces the cameras saw empty.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/align/cloud.h"
#include "core/align/model.h"

namespace vklabel::align {

struct VisibilityOptions {
  size_t max_views = 12;             // viewpoints used (evenly picked)
  double pixel_m = 0.003;            // virtual image pixel size at the object
  double occlusion_margin_m = 0.01;  // scene surface this far in front of a model point hides it
};

// Virtual depth images of the scene from its viewpoints, framing one sphere (where an object is or
// is searched): point splats, nearest depth per pixel.
class SceneVisibility {
 public:
  SceneVisibility(const AlignTarget& target, const Eigen::Vector3d& centre, double radius,
                  const VisibilityOptions& options = {}, double table_clearance_m = 0.005);

  // The samples (every stride-th) that some view must have measured when the model is at
  // T_world_object: facing the camera at < 84 degrees, in front of the model's own surface, not
  // behind scene surface, on a ray where the scene has data, above the table. Without viewpoints
  // (or none outside the sphere) every considered sample above the table counts.
  std::vector<uint32_t> expectedSamples(const ModelCloud& model, const Eigen::Isometry3d& T_world_object,
                                        size_t stride = 1) const;

 private:
  struct View {
    Eigen::Isometry3f T_view_world;  // z towards the sphere centre
    float focal = 0, centre = 0;     // pixels
    int size = 0;                    // square image
    std::vector<float> depth;        // nearest scene depth, +inf = no data
  };
  std::vector<View> views_;
  bool no_viewpoints_ = false;
  double pixel_m_;
  double occlusion_margin_m_;
  std::optional<Eigen::Isometry3d> T_world_table_;
  double table_clearance_m_;
};

// Thresholds of the pass/fail flag; docs/alignment.md explains the choice.
struct QualityOptions {
  double inlier_distance_m = 0.005;  // a scene point this close to the surface is explained by it
  double max_rmse_m = 0.003;
  double min_inlier_fraction = 0.8;
  double min_overlap = 0.6;
  double table_clearance_m = 0.005;  // model surface lower than this above the table is not expected
  size_t max_model_samples = 4000;   // model samples checked for the overlap
  VisibilityOptions visibility;
  int threads = 0;
};

struct FitQuality {
  double rmse_m = 0.0;           // point-to-plane RMS of the inliers
  double inlier_fraction = 0.0;  // of the scene points given, within inlier_distance of the surface
  double overlap = 0.0;          // of the expected model surface, within inlier_distance of a scene point
  size_t points = 0, inliers = 0;
  bool passed = false;
};

struct Residuals {
  size_t points = 0, inliers = 0;
  double rmse_m = 0.0;  // point-to-plane, inliers only
};

// Which thresholds of `options` a quality fails, as one line ("RMSE 4.1 mm > 3.0 mm; ..."); empty
// when it passes them all.
std::string qualityProblems(const FitQuality& quality, const QualityOptions& options = {});

// Residuals of scene points against the posed model surface.
Residuals residuals(const std::vector<Eigen::Vector3f>& scene_points, const ModelCloud& model,
                    const Eigen::Isometry3d& T_world_object, double inlier_distance_m, int threads = 0);

// Agreement of scene colours with the posed model's surface colours: the Pearson correlation of
// their luminance over the scene points within `distance_m` of the surface, which ignores the
// gain and offset of lighting and camera. It tells apart poses that geometry cannot (a box turned
// by 180 degrees). nullopt without colours on either side, with fewer than 50 such points, or
// when the matched model surface is nearly uniform in colour.
std::optional<double> colorAgreement(const std::vector<Eigen::Vector3f>& points,
                                     const std::vector<Eigen::Vector3f>& colors, const ModelCloud& model,
                                     const Eigen::Isometry3d& T_world_object, double distance_m);

// Quality of a pose: residuals of `points` (the crop around the pose) and the overlap against them
// under `visibility` (which must frame the posed model).
FitQuality evaluateFit(const std::vector<Eigen::Vector3f>& points, const ModelCloud& model,
                       const Eigen::Isometry3d& T_world_object, const SceneVisibility& visibility,
                       const QualityOptions& options = {});
// The same with the target's visibility framed on the posed model.
FitQuality evaluateFit(const std::vector<Eigen::Vector3f>& points, const ModelCloud& model,
                       const Eigen::Isometry3d& T_world_object, const AlignTarget& target,
                       const QualityOptions& options = {});

}  // namespace vklabel::align
