#pragma once
// The embedded deformation energy (Sumner et al. SIGGRAPH'07, as deformation_graph.h uses it)
// minimised by Levenberg-Marquardt on its normal equations, which are block-banded: every term
// couples nodes close in creation order (E_reg neighbours in time, a constraint the nodes of a
// point among the temporal_candidates nodes nearest its time), so a block profile Cholesky in
// that order has no fill outside the band. Nodes far from every constraint cost a few 12x12
// blocks each; a general sparse solver spent most of a loop event's solve on ordering and
// bookkeeping of the same system.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace vklabel::fusion {

struct GraphTerms {
  std::vector<Eigen::Vector3d> positions;  // g_j, nodes in creation order
  std::vector<bool> fixed;                 // kept at the identity
  struct Regularisation {
    uint32_t j, k;  // node j's transform predicts where node k goes
  };
  std::vector<Regularisation> regularisation;
  struct Constraint {
    std::array<uint32_t, 4> node;  // distinct
    std::array<double, 4> weight;
    Eigen::Vector3d source, target;
  };
  std::vector<Constraint> constraints;
  double w_rot = 1, w_reg = 10, w_con = 100;
};

struct GraphSolution {
  std::vector<Eigen::Matrix3d> R;  // per node, from the identity
  std::vector<Eigen::Vector3d> t;
  int iterations = 0;                         // accepted steps
  double initial_cost = 0, final_cost = 0;    // 1/2 sum of squared weighted residuals
  bool usable = false;                        // finite, and the factorisation never failed for good
};

// Starts from identity transforms; stops when an accepted step lowers the cost by less than
// 1e-6 of it, the step is below 1e-8 of the parameters, or after max_iterations steps.
GraphSolution solveGraph(const GraphTerms& terms, int max_iterations);

}  // namespace vklabel::fusion
