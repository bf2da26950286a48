#include "core/fusion/loop/graph_solver.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace vklabel::fusion {

namespace {

// Per node: R row-major (9), then t (3).
constexpr int kParams = 12;
using Block = Eigen::Matrix<double, kParams, kParams>;
using Vec = Eigen::Matrix<double, kParams, 1>;
using Jac = Eigen::Matrix<double, 3, kParams>;

// The lower block profile: row j holds blocks (j, k) for k in [first[j], j].
struct Profile {
  std::vector<uint32_t> first;
  std::vector<size_t> offset;
  std::vector<Block, Eigen::aligned_allocator<Block>> blocks;
  Block& at(size_t j, size_t k) { return blocks[offset[j] + (k - first[j])]; }
  const Block& at(size_t j, size_t k) const { return blocks[offset[j] + (k - first[j])]; }
};

// In place: the profile's lower Cholesky factor. False when a pivot block is not positive definite.
bool factor(Profile& L) {
  const size_t n = L.first.size();
  for (size_t j = 0; j < n; ++j)
    for (size_t k = L.first[j]; k <= j; ++k) {
      Block S = L.at(j, k);
      for (size_t m = std::max(L.first[j], L.first[k]); m < k; ++m) S.noalias() -= L.at(j, m) * L.at(k, m).transpose();
      if (k < j) {
        L.at(j, k) = L.at(k, k).triangularView<Eigen::Lower>().solve(S.transpose()).transpose();
      } else {
        Eigen::LLT<Block> llt(S);
        if (llt.info() != Eigen::Success) return false;
        L.at(j, j) = llt.matrixL();
      }
    }
  return true;
}

// Solves L L^T x = b in place.
void substitute(const Profile& L, std::vector<Vec>& b) {
  const size_t n = L.first.size();
  for (size_t j = 0; j < n; ++j) {
    for (size_t k = L.first[j]; k < j; ++k) b[j].noalias() -= L.at(j, k) * b[k];
    b[j] = L.at(j, j).triangularView<Eigen::Lower>().solve(b[j]);
  }
  for (size_t j = n; j-- > 0;) {
    b[j] = L.at(j, j).transpose().triangularView<Eigen::Upper>().solve(b[j]);
    for (size_t k = L.first[j]; k < j; ++k) b[k].noalias() -= L.at(j, k).transpose() * b[j];
  }
}

struct State {
  std::vector<Eigen::Matrix3d> R;
  std::vector<Eigen::Vector3d> t;
};

// A point's (or node's) rows: d/dR[i][c] = w d_c, d/dt_i = w.
Jac pointJacobian(const Eigen::Vector3d& d, double w) {
  Jac J = Jac::Zero();
  for (int i = 0; i < 3; ++i) {
    J.block<1, 3>(i, 3 * i) = w * d.transpose();
    J(i, 9 + i) = w;
  }
  return J;
}

class System {
 public:
  explicit System(const GraphTerms& terms) : terms_(terms), n_(terms.positions.size()) {
    profile_.first.resize(n_);
    for (size_t j = 0; j < n_; ++j) profile_.first[j] = uint32_t(j);
    auto touch = [&](const uint32_t* nodes, int count) {
      uint32_t lo = UINT32_MAX;
      for (int a = 0; a < count; ++a)
        if (!terms_.fixed[nodes[a]]) lo = std::min(lo, nodes[a]);
      for (int a = 0; a < count; ++a)
        if (!terms_.fixed[nodes[a]]) profile_.first[nodes[a]] = std::min(profile_.first[nodes[a]], lo);
    };
    for (const auto& r : terms_.regularisation) {
      const uint32_t nodes[2] = {r.j, r.k};
      touch(nodes, 2);
    }
    for (const auto& c : terms_.constraints) touch(c.node.data(), 4);
    profile_.offset.resize(n_ + 1, 0);
    for (size_t j = 0; j < n_; ++j) profile_.offset[j + 1] = profile_.offset[j] + (j - profile_.first[j] + 1);
    profile_.blocks.resize(profile_.offset[n_]);
    hessian_ = profile_;
    gradient_.resize(n_);
  }

  // 1/2 the sum of squared weighted residuals at s; with `linearise`, also J^T J and J^T r.
  double evaluate(const State& s, bool linearise) {
    if (linearise) {
      for (Block& b : hessian_.blocks) b.setZero();
      for (Vec& g : gradient_) g.setZero();
    }
    double cost = 0;
    const double sr = std::sqrt(terms_.w_rot), sg = std::sqrt(terms_.w_reg), sc = std::sqrt(terms_.w_con);
    for (size_t j = 0; j < n_; ++j) {
      // E_rot: the columns of R_j orthonormal.
      const Eigen::Matrix3d& R = s.R[j];
      const int pairs[6][2] = {{0, 1}, {0, 2}, {1, 2}, {0, 0}, {1, 1}, {2, 2}};
      Eigen::Matrix<double, 6, 1> r;
      Eigen::Matrix<double, 6, kParams> J = Eigen::Matrix<double, 6, kParams>::Zero();
      for (int q = 0; q < 6; ++q) {
        const int a = pairs[q][0], b = pairs[q][1];
        r[q] = sr * (R.col(a).dot(R.col(b)) - (a == b ? 1.0 : 0.0));
        for (int i = 0; i < 3; ++i) {
          J(q, 3 * i + a) += sr * R(i, b);
          J(q, 3 * i + b) += sr * R(i, a);
        }
      }
      cost += 0.5 * r.squaredNorm();
      if (linearise && !terms_.fixed[j]) {
        hessian_.at(j, j).noalias() += J.transpose() * J;
        gradient_[j].noalias() += J.transpose() * r;
      }
    }
    for (const auto& e : terms_.regularisation) {
      const Eigen::Vector3d& gj = terms_.positions[e.j];
      const Eigen::Vector3d& gk = terms_.positions[e.k];
      const Eigen::Vector3d r = sg * (s.R[e.j] * (gk - gj) + gj + s.t[e.j] - gk - s.t[e.k]);
      cost += 0.5 * r.squaredNorm();
      if (!linearise) continue;
      const Jac Jj = pointJacobian(gk - gj, sg);
      Jac Jk = Jac::Zero();
      for (int i = 0; i < 3; ++i) Jk(i, 9 + i) = -sg;
      const uint32_t nodes[2] = {e.j, e.k};
      const Jac* jacs[2] = {&Jj, &Jk};
      accumulate(nodes, jacs, 2, r);
    }
    for (const auto& c : terms_.constraints) {
      Eigen::Vector3d phi = Eigen::Vector3d::Zero();
      Jac J[4];
      for (int a = 0; a < 4; ++a) {
        const Eigen::Vector3d& g = terms_.positions[c.node[size_t(a)]];
        const double w = c.weight[size_t(a)];
        phi += w * (s.R[c.node[size_t(a)]] * (c.source - g) + g + s.t[c.node[size_t(a)]]);
        if (linearise) J[a] = pointJacobian(c.source - g, sc * w);
      }
      const Eigen::Vector3d r = sc * (phi - c.target);
      cost += 0.5 * r.squaredNorm();
      if (!linearise) continue;
      const Jac* jacs[4] = {&J[0], &J[1], &J[2], &J[3]};
      accumulate(c.node.data(), jacs, 4, r);
    }
    if (linearise)
      for (size_t j = 0; j < n_; ++j)
        if (terms_.fixed[j]) hessian_.at(j, j).setIdentity();  // with a zero gradient: no step
    return cost;
  }

  // Solves (H + lambda diag(H)) step = -g; false when not positive definite.
  bool step(double lambda, std::vector<Vec>& out, double& model_decrease) {
    factor_ = hessian_;
    for (size_t j = 0; j < n_; ++j)
      for (int i = 0; i < kParams; ++i)
        factor_.at(j, j)(i, i) += lambda * std::clamp(hessian_.at(j, j)(i, i), 1e-6, 1e32);
    if (!factor(factor_)) return false;
    out = gradient_;
    for (Vec& v : out) v = -v;
    substitute(factor_, out);
    // L(0) - L(step) = -step^T g - 1/2 step^T H step.
    model_decrease = 0;
    for (size_t j = 0; j < n_; ++j) {
      model_decrease -= out[j].dot(gradient_[j]);
      Vec Hs = Vec::Zero();
      for (size_t k = hessian_.first[j]; k <= j; ++k) Hs.noalias() += hessian_.at(j, k) * out[k];
      for (size_t i = j + 1; i < n_; ++i)
        if (hessian_.first[i] <= j) Hs.noalias() += hessian_.at(i, j).transpose() * out[i];
      model_decrease -= 0.5 * out[j].dot(Hs);
    }
    return true;
  }

 private:
  void accumulate(const uint32_t* nodes, const Jac* const* J, int count, const Eigen::Vector3d& r) {
    for (int a = 0; a < count; ++a) {
      const uint32_t ja = nodes[a];
      if (terms_.fixed[ja]) continue;
      gradient_[ja].noalias() += J[a]->transpose() * r;
      for (int b = 0; b < count; ++b) {
        const uint32_t jb = nodes[b];
        if (terms_.fixed[jb] || jb > ja) continue;
        hessian_.at(ja, jb).noalias() += J[a]->transpose() * *J[b];
      }
    }
  }

  const GraphTerms& terms_;
  size_t n_;
  Profile profile_, hessian_, factor_;
  std::vector<Vec> gradient_;
};

}  // namespace

GraphSolution solveGraph(const GraphTerms& terms, int max_iterations) {
  const size_t n = terms.positions.size();
  GraphSolution out;
  State s{std::vector<Eigen::Matrix3d>(n, Eigen::Matrix3d::Identity()), std::vector<Eigen::Vector3d>(n, Eigen::Vector3d::Zero())};
  System system(terms);
  double cost = system.evaluate(s, true);
  out.initial_cost = cost;
  // Levenberg-Marquardt with Nielsen's damping update, from a damping of 1e-4 (Ceres' default).
  double lambda = 1e-4, nu = 2;
  std::vector<Vec> delta;
  bool usable = true;
  for (int it = 0; it < max_iterations && cost > 0; ++it) {
    double model_decrease = 0;
    if (!system.step(lambda, delta, model_decrease)) {
      lambda *= nu, nu *= 2;
      if (lambda > 1e32) usable = false;
      if (!usable) break;
      continue;
    }
    State trial = s;
    double step_norm = 0, x_norm = 0;
    for (size_t j = 0; j < n; ++j) {
      for (int i = 0; i < 9; ++i) trial.R[j](i / 3, i % 3) += delta[j][i];
      trial.t[j] += delta[j].tail<3>();
      step_norm += delta[j].squaredNorm();
      x_norm += s.R[j].squaredNorm() + s.t[j].squaredNorm();
    }
    if (std::sqrt(step_norm) <= 1e-8 * (std::sqrt(x_norm) + 1e-8)) break;
    const double new_cost = system.evaluate(trial, false);
    const double rho = model_decrease > 0 ? (cost - new_cost) / model_decrease : -1;
    if (!(rho > 1e-3) || !std::isfinite(new_cost)) {
      lambda *= nu, nu *= 2;
      continue;
    }
    s = std::move(trial);
    ++out.iterations;
    const double decrease = cost - new_cost;
    cost = system.evaluate(s, true);
    lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
    nu = 2;
    if (decrease <= 1e-6 * (cost + decrease)) break;
  }
  out.final_cost = cost;
  out.R = std::move(s.R);
  out.t = std::move(s.t);
  bool finite = std::isfinite(cost);
  for (size_t j = 0; j < n && finite; ++j) finite = out.R[j].allFinite() && out.t[j].allFinite();
  out.usable = usable && finite;
  return out;
}

}  // namespace vklabel::fusion
