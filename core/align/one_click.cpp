#include "core/align/one_click.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/align/crop.h"
#include "core/align/detail/helpers.h"
#include "core/align/rotations.h"
#include "core/types/error.h"

namespace vklabel::align {

namespace {

struct Hypothesis {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  double score = 0.0;
};

// What the search knows about the click's surroundings.
struct Neighbourhood {
  std::vector<Eigen::Vector3f> points;              // target points within reach of the click
  PointIndex index;                                 // over `points`
  std::vector<Eigen::Vector3f> coarse;              // first-pass points
  std::vector<Eigen::Vector3f> subset;              // second-pass points, fitted and scored on
  Eigen::Vector3d normal;                           // surface normal at the click, towards the cameras
  Eigen::Vector3d view;                             // mean direction from the click to the cameras
  std::optional<Eigen::Vector3d> segment_centroid;  // of the points connected to the click
  Eigen::Vector3f click;
};

Neighbourhood gatherNeighbourhood(const AlignTarget& target, const ModelCloud& model, const Eigen::Vector3d& click,
                                  const OneClickOptions& o) {
  Neighbourhood nb;
  nb.click = click.cast<float>();
  const float reach = float(2.0 * model.radius + 0.01);  // any object point is this close to a click on it
  const Eigen::Vector3f c = click.cast<float>();
  SceneCloud near;
  for (const Eigen::Vector3f& p : target.points)
    if ((p - c).norm() <= reach) near.positions.push_back(p), near.normals.push_back(Eigen::Vector3f::UnitZ());
  // The search needs shape, not density: a few mm grid keeps dense maps and full-resolution frames cheap.
  nb.points = voxelDownsample(near, o.search_voxel_m).positions;
  VKL_CHECK(nb.points.size() >= 30) << "1-click: only " << nb.points.size() << " scene points within " << reach * 100
                                    << " cm of the click (" << click.transpose() << "); click on the object's surface";
  nb.index = PointIndex(nb.points);
  for (uint32_t i : detail::randomSubset(nb.points.size(), o.coarse_points, 5)) nb.coarse.push_back(nb.points[i]);
  for (uint32_t i : detail::randomSubset(nb.points.size(), o.search_points, 7)) nb.subset.push_back(nb.points[i]);

  nb.view = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : target.viewpoints) nb.view += (v - click).normalized();
  // Local plane of the points around the click (PCA), oriented towards the cameras.
  std::vector<uint32_t> local;
  nb.index.withinRadius(c, 0.015f, &local);
  Eigen::Vector3d n = nb.view.norm() > 1e-9 ? nb.view.normalized() : Eigen::Vector3d::UnitZ();
  if (local.size() >= 5) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (uint32_t i : local) mean += nb.points[i].cast<double>();
    mean /= double(local.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (uint32_t i : local)
      C += (nb.points[i].cast<double>() - mean) * (nb.points[i].cast<double>() - mean).transpose();
    const Eigen::Vector3d pca = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvectors().col(0);
    n = pca.dot(n) < 0 ? -pca : pca;
  }
  nb.normal = n;
  nb.view = nb.view.norm() > 1e-9 ? Eigen::Vector3d(nb.view.normalized()) : n;

  // The segment: points connected to the one nearest the click by 1 cm steps (objects on a table
  // are separate segments once the table is removed, unless they touch).
  const int64_t start = nb.index.nearest(c, 0.02f);
  if (start >= 0) {
    std::vector<uint8_t> seen(nb.points.size(), 0);
    std::vector<uint32_t> stack{uint32_t(start)}, step;
    seen[size_t(start)] = 1;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    size_t count = 0;
    while (!stack.empty()) {
      const uint32_t k = stack.back();
      stack.pop_back();
      sum += nb.points[k].cast<double>();
      ++count;
      nb.index.withinRadius(nb.points[k], 0.01f, &step);
      for (uint32_t j : step)
        if (!seen[j]) seen[j] = 1, stack.push_back(j);
    }
    nb.segment_centroid = sum / double(count);
  }
  return nb;
}

// explained x overlap x (1 - fraction of the model below the table).
double scorePose(const Neighbourhood& nb, const SceneVisibility& visibility, const AlignTarget& target,
                 const ModelCloud& model, const Eigen::Isometry3d& T, const OneClickOptions& o) {
  const float d = float(o.score_distance_m);
  const Eigen::Isometry3f T_ow = T.inverse().cast<float>(), T_wo = T.cast<float>();
  // The user clicked the object: a pose whose surface misses the click is another object's.
  if (model.index.nearest(T_ow * nb.click, float(o.click_distance_m)) < 0) return 0.0;
  size_t explained = 0;
  for (const Eigen::Vector3f& p : nb.subset) explained += model.index.nearest(T_ow * p, d) >= 0;
  const size_t stride = std::max<size_t>(1, model.samples.size() / 600);
  const std::vector<uint32_t> vis = visibility.expectedSamples(model, T, stride);
  if (vis.empty()) return 0.0;
  size_t covered = 0;
  for (uint32_t i : vis) covered += nb.index.nearest(T_wo * model.samples[i].position, d) >= 0;
  double below = 0.0;
  if (target.T_world_table) {
    const Eigen::RowVector4d up = (target.T_world_table->inverse() * T).matrix().row(2);
    size_t n = 0, under = 0;
    for (size_t i = 0; i < model.samples.size(); i += stride, ++n)
      under += up.head<3>().dot(model.samples[i].position.cast<double>()) + up[3] < -0.01;
    below = double(under) / double(n);
  }
  return double(explained) / double(nb.subset.size()) * double(covered) / double(vis.size()) * (1.0 - below);
}

std::vector<Eigen::Isometry3d> initialPoses(const Neighbourhood& nb, const ModelCloud& model,
                                            const Eigen::Vector3d& click, int rotations) {
  const size_t stride = std::max<size_t>(1, model.samples.size() / 2000);
  std::vector<Eigen::Isometry3d> out;
  for (const Eigen::Matrix3d& R : uniformRotations(rotations)) {
    // Surface touching the click: the model's extreme point along the click normal (in the
    // object frame) goes to the click.
    const Eigen::Vector3d u = R.transpose() * nb.normal, v = R.transpose() * nb.view;
    double h = -1e9;
    Eigen::Vector3d front = Eigen::Vector3d::Zero();
    size_t nfront = 0;
    for (size_t i = 0; i < model.samples.size(); i += stride) {
      const Eigen::Vector3d p = model.samples[i].position.cast<double>();
      h = std::max(h, (p - model.centroid).dot(u));
      if (model.samples[i].normal.cast<double>().dot(v) > 0.1) front += p, ++nfront;
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = click - h * nb.normal - R * model.centroid;
    out.push_back(T);
    // The centroid of the model surface facing the cameras on the segment's centroid.
    if (nb.segment_centroid && nfront > 0) {
      T.translation() = *nb.segment_centroid - R * (front / double(nfront));
      out.push_back(T);
    }
  }
  return out;
}

std::string fixed(double x, int decimals, const char* unit) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(decimals);
  os << x << unit;
  return os.str();
}
std::string percent(double x) { return fixed(100.0 * x, 1, " %"); }

// The target restricted to the points within `radius` of the click: refinement crops stay cheap.
AlignTarget localTarget(const AlignTarget& target, const Eigen::Vector3d& click, double radius) {
  AlignTarget local;
  local.viewpoints = target.viewpoints;
  local.T_world_table = target.T_world_table;
  const Eigen::Vector3f c = click.cast<float>();
  for (size_t i = 0; i < target.points.size(); ++i)
    if ((target.points[i] - c).norm() <= radius) {
      local.points.push_back(target.points[i]);
      if (!target.colors.empty()) local.colors.push_back(target.colors[i]);
    }
  return local;
}

// Columns: the principal axes of the model surface (object frame).
Eigen::Matrix3d principalAxes(const ModelCloud& model) {
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const SurfacePoint& s : model.samples) {
    const Eigen::Vector3d d = s.position.cast<double>() - model.centroid;
    C += d * d.transpose();
  }
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvectors();
}

// The object-frame transform turning the model by `angle` about `axis` through its centroid.
Eigen::Isometry3d turnAboutCentroid(const ModelCloud& model, const Eigen::Vector3d& axis, double angle) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = model.centroid - T.linear() * model.centroid;
  return T;
}

std::vector<Eigen::Vector3f> cropPoints(const AlignTarget& t, const ModelCloud& model, const Eigen::Isometry3d& T,
                                        const CropOptions& crop) {
  std::vector<Eigen::Vector3f> out;
  for (uint32_t i : cropNearModel(t.points, model, T, crop)) out.push_back(t.points[i]);
  return out;
}

// The rotation axis (object frame, through the centroid) along which the point-to-plane error of
// the points grows slowest: the eigenvector of the smallest eigenvalue of the 6x6 information
// matrix, with lever arms in units of the model radius (Gelfand et al., 3DIM 2003).
Eigen::Vector3d weakestRotation(const std::vector<Eigen::Vector3f>& points, const ModelCloud& model,
                                const Eigen::Isometry3d& T, double distance_m) {
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  const Eigen::Isometry3f T_ow = T.inverse().cast<float>();
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3f q = T_ow * p;
    const int64_t j = model.index.nearest(q, float(distance_m));
    if (j < 0) continue;
    const Eigen::Vector3d n = model.samples[size_t(j)].normal.cast<double>();
    Eigen::Matrix<double, 6, 1> J;
    J << ((q.cast<double>() - model.centroid) / model.radius).cross(n), n;
    H += J * J.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(H);
  // The weakest direction with a rotational part (a pure slide has none to probe).
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d w = es.eigenvectors().col(k).head<3>();
    if (w.norm() > 0.5) return w.normalized();
  }
  return Eigen::Vector3d::UnitZ();
}

// Whether pose a explains significantly more of the points than pose b: a sign test on the points
// only one of them explains (a - b at least 3 standard deviations of a + b). It resolves poses that
// differ in a small part the scores barely weigh, such as a mug's handle. The points should be
// about independent (the downsampled neighbourhood): dense clouds make any difference "significant".
bool clearlyBetter(const std::vector<Eigen::Vector3f>& points, const ModelCloud& model, const Eigen::Isometry3d& a,
                   const Eigen::Isometry3d& b, double distance_m) {
  const Eigen::Isometry3f A = a.inverse().cast<float>(), B = b.inverse().cast<float>();
  const float d = float(distance_m);
  double only_a = 0, only_b = 0;
  for (const Eigen::Vector3f& p : points) {
    const bool ea = model.index.nearest(A * p, d) >= 0, eb = model.index.nearest(B * p, d) >= 0;
    only_a += ea && !eb;
    only_b += eb && !ea;
  }
  return only_a - only_b >= 3.0 * std::sqrt(only_a + only_b + 1.0);
}

// A model with a declared continuous symmetry looks the same at every turn about its axis, but
// its colours (a can's label) do not: T is turned to the step of `steps` about the axis whose
// colours agree best with the scene's (on `points`, a subset), which returns that agreement.
// Without it colour could not tell a can from its upside-down twin: both would be at some turn.
std::optional<double> bestColourTurn(const std::vector<Eigen::Vector3f>& points,
                                     const std::vector<Eigen::Vector3f>& colors, const ModelCloud& model,
                                     Eigen::Isometry3d& T, double distance_m, int steps) {
  const ContinuousSymmetry& c = model.symmetries.continuous.front();
  std::optional<double> best;
  Eigen::Isometry3d best_T = T;
  for (int k = 0; k < steps; ++k) {
    Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
    turn.linear() = Eigen::AngleAxisd(2.0 * M_PI * k / steps, c.axis.normalized()).toRotationMatrix();
    turn.translation() = c.offset - turn.linear() * c.offset;
    const std::optional<double> a = colorAgreement(points, colors, model, T * turn, distance_m);
    if (a && (!best || *a > *best)) best = a, best_T = T * turn;
  }
  T = best_T;
  return best;
}

bool samePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double max_angle_rad, double max_shift_m) {
  const Eigen::Isometry3d d = a.inverse() * b;
  return Eigen::AngleAxisd(d.linear()).angle() <= max_angle_rad &&
         (a.translation() - b.translation()).norm() <= max_shift_m;
}

}  // namespace

OneClickResult alignOneClick(const AlignTarget& target, const ModelCloud& model, const Eigen::Vector3d& click,
                             const OneClickOptions& o) {
  const Neighbourhood nb = gatherNeighbourhood(target, model, click, o);
  const double reach = 2.0 * model.radius + 0.01;
  const AlignTarget local = localTarget(target, click, reach + 0.01);
  const SceneVisibility visibility(target, click, reach, o.refine.quality.visibility,
                                   o.refine.quality.table_clearance_m);
  OneClickResult res;
  res.neighbourhood = nb.points.size();

  // Global search in two passes: every initial pose gets a short coarse ICP on a few points; the
  // best share continues with a finer ICP and the full score.
  const std::vector<Eigen::Isometry3d> init = initialPoses(nb, model, click, o.rotations);
  res.hypotheses = int(init.size());
  const int workers = detail::workerCount(o.threads, init.size(), 8);
  std::vector<Hypothesis> hyp(init.size());
  const float coarse_d = float(2.0 * o.score_distance_m);
  detail::parallelChunks(init.size(), workers, [&](size_t b, size_t e, int) {
    for (size_t k = b; k < e; ++k) {
      const Eigen::Isometry3d T = icp(nb.coarse, model, init[k], o.coarse_icp).T_world_object;
      const Eigen::Isometry3f T_ow = T.inverse().cast<float>();
      size_t explained = 0;
      for (const Eigen::Vector3f& p : nb.coarse) explained += model.index.nearest(T_ow * p, coarse_d) >= 0;
      hyp[k] = {T, double(explained)};
    }
  });
  std::sort(hyp.begin(), hyp.end(), [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
  hyp.resize(
      std::min(hyp.size(), std::max(size_t(o.refine_best), size_t(std::ceil(o.keep_fraction * double(hyp.size()))))));
  detail::parallelChunks(hyp.size(), detail::workerCount(o.threads, hyp.size(), 8), [&](size_t b, size_t e, int) {
    for (size_t k = b; k < e; ++k) {
      const Eigen::Isometry3d T = icp(nb.subset, model, hyp[k].T, o.search_icp).T_world_object;
      hyp[k] = {T, scorePose(nb, visibility, target, model, T, o)};
    }
  });
  std::sort(hyp.begin(), hyp.end(), [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });

  // The best few distinct poses. Distinct by pose, not by shape, so that poses only colour can tell
  // apart are both kept.
  std::vector<Hypothesis> picked;
  for (const Hypothesis& h : hyp) {
    if (int(picked.size()) >= o.refine_best || h.score <= 0) break;
    bool distinct = true;
    for (const Hypothesis& p : picked) distinct = distinct && !samePose(h.T, p.T, 15.0 * M_PI / 180.0, 0.015);
    if (distinct) picked.push_back(h);
  }
  VKL_CHECK(!picked.empty()) << "1-click: no pose of '" << model.name << "' explains the points near the click";
  // Refined in parallel, one core each (their ICPs are too short to split).
  RefineOptions ro = o.refine;
  // The candidates already passed the search's finest ICP level; refinement starts from there.
  const double start = o.search_icp.max_distances_m.empty() ? 1e9 : o.search_icp.max_distances_m.back();
  std::erase_if(ro.icp.max_distances_m, [&](double d) { return d > start; });
  if (ro.icp.max_distances_m.empty()) ro.icp.max_distances_m = o.refine.icp.max_distances_m;
  // Candidates are compared on a lighter refinement; the chosen one gets the full one at the end.
  ro.icp.max_points = std::min<size_t>(ro.icp.max_points ? ro.icp.max_points : 1000, 1000);
  ro.max_rounds = std::min(ro.max_rounds, 2);
  ro.icp.threads = 1;
  ro.quality.threads = 1;
  std::vector<OneClickCandidate> cands;
  // Colour is compared on a subset of the local points (enough for a correlation, cheap to sweep).
  std::vector<Eigen::Vector3f> color_points, color_values;
  const bool colored_scene = !model.colors.empty() && !local.colors.empty();
  if (colored_scene)
    for (uint32_t i : detail::randomSubset(local.points.size(), 1500, 11))
      color_points.push_back(local.points[i]), color_values.push_back(local.colors[i]);
  const bool turn_by_colour = colored_scene && !model.symmetries.continuous.empty();
  const auto refineAll = [&](const std::vector<Eigen::Isometry3d>& starts) {
    std::vector<std::optional<OneClickCandidate>> refined(starts.size());
    detail::parallelChunks(
        starts.size(), detail::workerCount(o.threads, starts.size(), 1), [&](size_t b, size_t e, int) {
          for (size_t k = b; k < e; ++k) {
            try {
              OneClickCandidate c;
              c.fit = refinePose(local, model, starts[k], ro, &visibility);
              c.score = scorePose(nb, visibility, target, model, c.fit.T_world_object, o);
              c.color = turn_by_colour ? bestColourTurn(color_points, color_values, model, c.fit.T_world_object,
                                                        o.score_distance_m, o.color_sweep_steps)
                                       : colorAgreement(local.points, local.colors, model, c.fit.T_world_object,
                                                        o.score_distance_m);
              refined[k] = c;
            } catch (const Error&) {
              // The start lost its points during refinement: not a candidate.
            }
          }
        });
    for (const auto& c : refined) {
      if (!c) continue;
      bool duplicate = false;  // converged onto a pose already refined
      for (const OneClickCandidate& d : cands)
        duplicate = duplicate || samePose(c->fit.T_world_object, d.fit.T_world_object, 0.02, 0.002);
      if (!duplicate) cands.push_back(*c);
    }
    std::sort(cands.begin(), cands.end(),
              [](const OneClickCandidate& a, const OneClickCandidate& b) { return a.score > b.score; });
  };
  std::vector<Eigen::Isometry3d> starts;
  for (const Hypothesis& h : picked) starts.push_back(h.T);
  refineAll(starts);
  VKL_CHECK(!cands.empty()) << "1-click: every candidate pose of '" << model.name << "' lost its scene points";
  // Probes around the best pose, so that poses it could be confused with are candidates too: half
  // turns about the model's principal axes (the symmetries of box-like shapes, which only colour
  // tells apart), and turns both ways about the direction the visible shape constrains least (a
  // mug seen without its handle turns freely about its axis).
  const Eigen::Isometry3d T_best = cands.front().fit.T_world_object;
  const Eigen::Matrix3d principal = principalAxes(model);
  const Eigen::Vector3d weak =
      weakestRotation(cropPoints(local, model, T_best, ro.crop), model, T_best, o.score_distance_m);
  std::vector<Eigen::Isometry3d> probes;
  for (int k = 0; k < 3; ++k) probes.push_back(T_best * turnAboutCentroid(model, principal.col(k), M_PI));
  for (double angle : {-o.probe_angle_rad, o.probe_angle_rad})
    probes.push_back(T_best * turnAboutCentroid(model, weak, angle));
  starts.clear();
  for (const Eigen::Isometry3d& p : probes) {  // unless a candidate already started there
    bool known = false;
    for (const Hypothesis& h : picked) known = known || samePose(p, h.T, 15.0 * M_PI / 180.0, 0.015);
    if (!known) starts.push_back(p);
  }
  // A shape that turns into itself about that axis (a can) is placed by colour alone: sweep the turn
  // in fine steps, without ICP (the geometry does not change), and refine the best-coloured one.
  // Where the library declares the turn a symmetry, every candidate is turned so (bestColourTurn).
  if (colored_scene && !turn_by_colour) {
    double best_color = -2.0;
    Eigen::Isometry3d best_turn = T_best;
    for (int k = 1; k < o.color_sweep_steps; ++k) {
      const Eigen::Isometry3d T = T_best * turnAboutCentroid(model, weak, 2.0 * M_PI * k / o.color_sweep_steps);
      const std::optional<double> c = colorAgreement(color_points, color_values, model, T, o.score_distance_m);
      if (c && *c > best_color) best_color = *c, best_turn = T;
    }
    if (best_color > -2.0) starts.push_back(best_turn);
  }
  // A small part may pin that turn (a mug's handle, which the best pose may have put on the wrong
  // side) where the score barely weighs it: turns all round, each polished by the search's ICP;
  // those that score nearly as well as the best and end elsewhere are candidates too, for colour
  // (or the sign test) to tell apart.
  {
    const int turns = 36;
    std::vector<std::pair<double, Eigen::Isometry3d>> swept(turns - 1);
    detail::parallelChunks(swept.size(), detail::workerCount(o.threads, swept.size(), 4), [&](size_t b, size_t e, int) {
      for (size_t k = b; k < e; ++k) {
        const Eigen::Isometry3d T0 = T_best * turnAboutCentroid(model, weak, 2.0 * M_PI * double(k + 1) / turns);
        const Eigen::Isometry3d T = icp(nb.subset, model, T0, o.search_icp).T_world_object;
        swept[k] = {scorePose(nb, visibility, target, model, T, o), T};
      }
    });
    for (const auto& [score, T] : swept)
      if (score >= o.unsure_ratio * cands.front().score && !samePose(T, T_best, 15.0 * M_PI / 180.0, 0.015))
        starts.push_back(T);
  }
  refineAll(starts);

  // Contenders score within unsure_ratio of the best; colour ranks them when every one has it.
  const double top = cands.front().score;
  std::vector<const OneClickCandidate*> contenders;
  bool colored = true;
  for (const OneClickCandidate& c : cands)
    if (c.score >= o.unsure_ratio * top) contenders.push_back(&c), colored = colored && c.color.has_value();
  // Colour only ranks when the best agreement is a real one, not correlation noise around zero.
  double best_color = -1.0;
  for (const OneClickCandidate* c : contenders) best_color = std::max(best_color, c->color.value_or(-1.0));
  colored = colored && best_color >= o.min_color_agreement;
  if (colored)
    std::stable_sort(contenders.begin(), contenders.end(),
                     [](const OneClickCandidate* a, const OneClickCandidate* b) { return *a->color > *b->color; });
  res.candidates = cands;
  const OneClickCandidate& best = *contenders.front();
  try {
    res.best = refinePose(local, model, best.fit.T_world_object, o.refine, &visibility);  // the full refinement
  } catch (const Error&) {
    res.best = best.fit;  // cannot lose its points where the lighter one kept them, but keep that one if so
  }
  res.best_score = best.score;
  res.best_color = best.color;
  // The strongest pose that is a different answer, and whether it really competes. Poses equal up
  // to a declared symmetry are one answer; a near-symmetric twin the library does not declare (a
  // box turned by 180 degrees) is another answer, however alike the shapes: only colour or the
  // points one of them alone explains can rule it out.
  const OneClickCandidate* rival = nullptr;
  bool competes = false;
  std::vector<const OneClickCandidate*> answers{&best};  // distinct answers, for the rivals
  for (const OneClickCandidate& c : cands) {
    bool known = false;
    for (const OneClickCandidate* a : answers)
      known = known || symmetricAdd(model, c.fit.T_world_object, a->fit.T_world_object) <= o.same_answer_m;
    if (known) continue;
    answers.push_back(&c);
    const bool contender = c.score >= o.unsure_ratio * top;
    const bool settled = contender && ((colored && *best.color - *c.color >= o.color_margin) ||
                                       clearlyBetter(nb.points, model, best.fit.T_world_object, c.fit.T_world_object,
                                                     o.score_distance_m));
    if (!rival) rival = &c;
    if (contender && !settled) {
      if (!competes) rival = &c;
      competes = true;
      res.rivals.push_back(c.fit);
    }
  }
  if (rival) {
    res.runner_up = rival->fit;
    res.runner_up_score = rival->score;
  }
  if (!res.best.quality.passed) {
    res.reason = "the best pose fails the quality check (RMSE " + fixed(res.best.quality.rmse_m * 1000, 1, " mm") +
                 ", inliers " + percent(res.best.quality.inlier_fraction) + ", overlap " +
                 percent(res.best.quality.overlap) + ")";
  } else if (competes) {
    res.reason =
        "a different pose scores nearly as well (" + percent(rival->score) + " vs " + percent(best.score) + ")";
  }
  res.sure = res.reason.empty();
  return res;
}

}  // namespace vklabel::align
