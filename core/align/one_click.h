#pragma once
// 1-click alignment: the user clicks one point on the object and names the mesh. A global search
// over the click's neighbourhood proposes poses: every rotation of a uniform SO(3) grid, each with
// two translations (the model surface touching the click along its normal; the model's front
// centroid on the centroid of the scene segment holding the click), each polished by a short ICP
// and scored by explained points x overlap (a largest-common-pointset score, as in 4PCS, Aiger et
// al. 2008, with the overlap term penalising model surface the cameras should have seen but did
// not). The best few distinct poses are refined (crop + ICP), together with probes around the best
// one: half turns about the model's principal axes and turns about the least constrained axis.
// Poses equal up to a symmetry the library declares (ModelCloud::symmetries) are one answer; poses
// that geometry alone cannot tell apart but the library does not declare alike (a box turned by
// 180 degrees) are different answers, told apart by colour where model and scene have it. The
// result is "unsure" when a different answer scores nearly as well and neither colour nor a sign
// test on the points settles it, or when the best pose fails the quality check: then use 3
// clicks. docs/alignment.md has the details.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/align/refine.h"

namespace vklabel::align {

struct OneClickOptions {
  int rotations = 180;            // uniformRotations(n): any rotation within ~22 degrees on average
  double search_voxel_m = 0.003;  // the neighbourhood is downsampled to this grid for the search
  size_t coarse_points = 150;     // first pass: every hypothesis, 3 cm ICP on this many points
  double keep_fraction = 0.3;     // best share of hypotheses that goes on to the second pass
  size_t search_points = 300;     // second pass: 1.5 cm ICP and the score on this many points
  IcpOptions coarse_icp{.max_distances_m = {0.03}, .max_iterations = 4, .max_points = 0, .threads = 1};
  IcpOptions search_icp{.max_distances_m = {0.015}, .max_iterations = 6, .max_points = 0, .threads = 1};
  double score_distance_m = 0.005;  // a point is explained / a model sample supported within this
  int refine_best = 4;              // hypotheses refined (distinct by 15 degrees or 1.5 cm), besides the probes
  // Two poses are one answer when their ADD, minimised over the model's declared symmetries
  // (symmetricAdd), is at most this: half the 10 mm a stored 1-click pose may be off.
  double same_answer_m = 0.005;
  double unsure_ratio = 0.9;         // poses scoring at least this x the best compete with it
  double color_margin = 0.1;         // colour correlation lead that settles a competition
  double min_color_agreement = 0.2;  // colour ranks poses only when the best correlates at least this well
  double probe_angle_rad = 0.5;      // turn about the least constrained axis tried both ways (~30 degrees)
  int color_sweep_steps = 72;        // turns (5 degrees apart) about that axis scored by colour alone
  double click_distance_m = 0.01;    // a pose must put its surface this close to the click
  RefineOptions refine;
  int threads = 0;  // hypotheses in parallel; 0 = all cores
};

// One refined pose of the search.
struct OneClickCandidate {
  PoseFit fit;
  double score = 0.0;           // explained x overlap on the click's neighbourhood
  std::optional<double> color;  // colorAgreement, when both sides have colour
};

struct OneClickResult {
  bool sure = false;
  std::string reason;  // why unsure (empty when sure)
  PoseFit best;
  double best_score = 0.0;
  std::optional<double> best_color;  // colorAgreement of the best pose
  std::optional<PoseFit> runner_up;  // best pose that is a different answer (symmetricAdd > same_answer_m)
  double runner_up_score = 0.0;
  // Every different answer that competes with the best and that neither colour nor the sign test
  // rules out, the runner-up first (distinct up to same_answer_m); empty when sure.
  std::vector<PoseFit> rivals;
  // The best pose, then the rivals: what settleByColor takes.
  std::vector<PoseFit> answers() const {
    std::vector<PoseFit> a{best};
    a.insert(a.end(), rivals.begin(), rivals.end());
    return a;
  }
  std::vector<OneClickCandidate> candidates;  // every refined pose, best score first (a GUI can offer them)
  size_t neighbourhood = 0;                   // scene points searched (after downsampling)
  int hypotheses = 0;
};

// Throws when fewer than 30 scene points are near the click or no pose explains them.
OneClickResult alignOneClick(const AlignTarget& target, const ModelCloud& model, const Eigen::Vector3d& click,
                             const OneClickOptions& options = {});

}  // namespace vklabel::align
