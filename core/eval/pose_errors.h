#pragma once
// Pose errors of one object: the BOP benchmark's VSD, MSSD and MSPD (Hodan et al., "BOP:
// Benchmark for 6D Object Pose Estimation", ECCV 2018; BOP Challenge 2019 for MSSD/MSPD) and
// ADD / ADD-S (Hinterstoisser et al., ACCV 2012), with bop_toolkit's definitions
// (bop_toolkit_lib/pose_error.py) and symmetry handling (misc.get_symmetry_transformations).
// Poses are T_camera_object, metres; model points in the object frame; pixels as
// docs/conventions.md (centres at integer coordinates, the convention bop_toolkit uses too).
#include <Eigen/Geometry>
#include <vector>

#include "core/types/image.h"
#include "core/types/intrinsics.h"
#include "core/types/symmetry.h"

namespace vklabel::eval {

// The symmetry transformations an error is minimised over: the identity, the discrete ones, and
// each continuous one sampled so that the model point furthest from the axis moves at most
// `max_sym_disc_step` of the diameter between samples (BOP uses 0.01), composed as bop_toolkit
// composes them (continuous after discrete).
std::vector<Eigen::Isometry3d> symmetryTransforms(const ObjectSymmetries& symmetries,
                                                  double max_sym_disc_step = 0.01);

// Mean distance between the model points in the two poses.
double add(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const std::vector<Eigen::Vector3d>& points);
// ADD-S (bop_toolkit's "adi"): mean distance from each point in the true pose to the nearest
// point in the estimated pose.
double addS(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const std::vector<Eigen::Vector3d>& points);
// Maximum symmetry-aware surface distance, metres: min over `symmetries` of the largest point
// distance to the true pose composed with the symmetry.
double mssd(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const std::vector<Eigen::Vector3d>& points,
            const std::vector<Eigen::Isometry3d>& symmetries);
// Maximum symmetry-aware projection distance, pixels.
double mspd(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const Intrinsics& K,
            const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Isometry3d>& symmetries);
// Rotation error in degrees and translation error in metres (bop_toolkit's re / te).
double rotationErrorDeg(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt);
double translationError(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt);

struct VsdOptions {
  double delta = 0.015;               // visibility tolerance, metres (BOP: 15 mm)
  std::vector<double> taus = {0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5};  // BOP19, with normalisation
  bool normalized_by_diameter = true;  // taus are fractions of `diameter`
  double diameter = 0;                // metres; needed when normalised
  enum class Cost { Step, TruncatedLinear } cost = Cost::Step;
};

// Visible surface discrepancy, one error per tau, from the model's depth rendered in the
// estimated and the true pose and the test (sensor) depth, all in metres with 0 = none, and
// BOP19's visibility (missing test depth counts as visible).
std::vector<double> vsd(const ImageF32& depth_est, const ImageF32& depth_gt, const ImageF32& depth_test,
                        const Intrinsics& K, const VsdOptions& options);

}  // namespace vklabel::eval
