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
using ConstPanel = Eigen::Map<const Eigen::Matrix<double, kParams, Eigen::Dynamic>>;

// Every term but E_rot moves a point by node transforms, and its Jacobian on node j is
// I3 (x) u_j^T for u_j = w [d; 1] when the parameters are ordered per coordinate i as
// (R[i][0], R[i][1], R[i][2], t_i): its J^T J block is I3 (x) u_j u_k^T, and u does not depend
// on the transforms. So those terms' J^T J is kept as 4x4 blocks built once per solve (16
// products a pair of nodes, not the 144 of a 12x12 block); only E_rot's diagonal blocks and the
// gradient change from step to step. This is where parameter c of coordinate i sits in a block.
constexpr int param(int i, int c) { return c < 3 ? 3 * i + c : 9 + i; }
Eigen::Vector4d pointRow(const Eigen::Vector3d& d, double w) { return {w * d.x(), w * d.y(), w * d.z(), w}; }
void kronecker(const Eigen::Matrix4d& A, Block& H) {  // H = I3 (x) A
  H.setZero();
  for (int i = 0; i < 3; ++i)
    for (int c = 0; c < 4; ++c)
      for (int d = 0; d < 4; ++d) H(param(i, c), param(i, d)) = A(c, d);
}
// Node j's parameters of coordinate i in a vector of 12 per node, and adding to them.
Eigen::Vector4d coordinate(const Eigen::VectorXd& x, size_t j, int i) {
  const double* p = x.data() + kParams * j;
  return {p[param(i, 0)], p[param(i, 1)], p[param(i, 2)], p[param(i, 3)]};
}
void addCoordinate(Eigen::VectorXd& x, size_t j, int i, const Eigen::Vector4d& v) {
  double* p = x.data() + kParams * j;
  for (int c = 0; c < 4; ++c) p[param(i, c)] += v[c];
}

// The lower block profile: row j holds blocks (j, k) for k in [first[j], j], stored one after
// the other, so a row's blocks are one 12 x 12 (j - first[j] + 1) column-major panel.
struct Profile {
  std::vector<uint32_t> first;
  std::vector<size_t> offset;
  std::vector<Block, Eigen::aligned_allocator<Block>> blocks;
  Block& at(size_t j, size_t k) { return blocks[offset[j] + (k - first[j])]; }
  const Block& at(size_t j, size_t k) const { return blocks[offset[j] + (k - first[j])]; }
  // Blocks (j, k) for k in [from, to) side by side.
  ConstPanel row(size_t j, size_t from, size_t to) const {
    return ConstPanel(at(j, from).data(), kParams, Eigen::Index(kParams * (to - from)));
  }
};

// S -= A B^T for A, B 12 x k column-major (row panels), S column-major: the factorisation's
// inner loop. Written out in tiles whose accumulators stay in registers, because a general
// matrix product spends more on packing and blocking than on the arithmetic of blocks this small.
template <int Rows, int Cols>
[[gnu::always_inline]] inline void subtractProductTiles(double* S, const double* A, const double* B, size_t k) {
  for (int r0 = 0; r0 < kParams; r0 += Rows)
    for (int c0 = 0; c0 < kParams; c0 += Cols) {
      double acc[Cols][Rows] = {};
      for (size_t m = 0; m < k; ++m) {
        const double* a = A + kParams * m + r0;
        const double* b = B + kParams * m + c0;
        for (int c = 0; c < Cols; ++c)
          for (int r = 0; r < Rows; ++r) acc[c][r] += a[r] * b[c];
      }
      for (int c = 0; c < Cols; ++c)
        for (int r = 0; r < Rows; ++r) S[kParams * (c0 + c) + r0 + r] -= acc[c][r];
    }
}

#if defined(__GNUC__) && defined(__x86_64__)
// The build targets baseline x86-64 (SSE2, two doubles a register); where the CPU has AVX2 and
// FMA (four, and fused multiply-adds) the same loop runs compiled for them, in 12 x 3 tiles that
// fill its 16 registers.
[[gnu::target("avx2,fma")]] void subtractProductAvx2(double* S, const double* A, const double* B, size_t k) {
  subtractProductTiles<12, 3>(S, A, B, k);
}
bool hasAvx2() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return has;
}
#endif

void subtractProduct(Block& S, const double* A, const double* B, size_t k) {
#if defined(__GNUC__) && defined(__x86_64__)
  if (hasAvx2()) return subtractProductAvx2(S.data(), A, B, k);
#endif
  subtractProductTiles<4, 6>(S.data(), A, B, k);
}

// In place: the profile's lower Cholesky factor, row by row (left-looking), each block's update
// from the blocks left of it one panel product. The terms couple nodes close in creation
// order, so a fill-reducing ordering would save little here (at most about a tenth of the block
// products on the tests' graphs, on some none). False when a pivot block is not positive definite.
bool factor(Profile& L, std::vector<Vec>& inverse_pivot) {
  const size_t n = L.first.size();
  inverse_pivot.resize(n);
  for (size_t j = 0; j < n; ++j)
    for (size_t k = L.first[j]; k <= j; ++k) {
      Block& S = L.at(j, k);
      const size_t m0 = std::max(L.first[j], L.first[k]);
      if (m0 < k) subtractProduct(S, L.at(j, m0).data(), L.at(k, m0).data(), kParams * (k - m0));
      if (k < j) {
        // S L_kk^-T, column by column (the pivot's reciprocals from its factorisation).
        const Block& P = L.at(k, k);
        for (int c = 0; c < kParams; ++c) {
          for (int m = 0; m < c; ++m) S.col(c) -= P(c, m) * S.col(m);
          S.col(c) *= inverse_pivot[k][c];
        }
      } else {
        Eigen::LLT<Eigen::Ref<Block>> llt(S);  // in place: S becomes its factor's lower triangle
        if (llt.info() != Eigen::Success) return false;
        S.triangularView<Eigen::StrictlyUpper>().setZero();
        inverse_pivot[j] = S.diagonal().cwiseInverse();
      }
    }
  return true;
}

// Solves L L^T x = b in place (b: 12 per node).
void substitute(const Profile& L, Eigen::VectorXd& b) {
  const size_t n = L.first.size();
  auto seg = [&](size_t from, size_t to) { return b.segment(Eigen::Index(kParams * from), Eigen::Index(kParams * (to - from))); };
  for (size_t j = 0; j < n; ++j) {
    if (L.first[j] < j) seg(j, j + 1).noalias() -= L.row(j, L.first[j], j) * seg(L.first[j], j);
    L.at(j, j).triangularView<Eigen::Lower>().solveInPlace(seg(j, j + 1));
  }
  for (size_t j = n; j-- > 0;) {
    L.at(j, j).transpose().triangularView<Eigen::Upper>().solveInPlace(seg(j, j + 1));
    if (L.first[j] < j) seg(L.first[j], j).noalias() -= L.row(j, L.first[j], j).transpose() * seg(j, j + 1);
  }
}

struct State {
  std::vector<Eigen::Matrix3d> R;
  std::vector<Eigen::Vector3d> t;
};

class System {
 public:
  explicit System(const GraphTerms& terms) : terms_(terms), n_(terms.positions.size()) {
    factor_.first.resize(n_);
    for (size_t j = 0; j < n_; ++j) factor_.first[j] = uint32_t(j);
    const State identity{std::vector<Eigen::Matrix3d>(n_, Eigen::Matrix3d::Identity()),
                         std::vector<Eigen::Vector3d>(n_, Eigen::Vector3d::Zero())};
    pointTerms(identity, [&](const uint32_t* nodes, const Eigen::Vector4d*, int count, const Eigen::Vector3d&) {
      uint32_t lo = UINT32_MAX;
      for (int a = 0; a < count; ++a)
        if (!terms_.fixed[nodes[a]]) lo = std::min(lo, nodes[a]);
      for (int a = 0; a < count; ++a)
        if (!terms_.fixed[nodes[a]]) factor_.first[nodes[a]] = std::min(factor_.first[nodes[a]], lo);
    });
    factor_.offset.resize(n_ + 1, 0);
    for (size_t j = 0; j < n_; ++j) factor_.offset[j + 1] = factor_.offset[j] + (j - factor_.first[j] + 1);
    factor_.blocks.resize(factor_.offset[n_]);
    // The point terms' J^T J does not depend on the node transforms: it is built once.
    outer_.assign(factor_.blocks.size(), Eigen::Matrix4d::Zero());
    pointTerms(identity, [&](const uint32_t* nodes, const Eigen::Vector4d* u, int count, const Eigen::Vector3d&) {
      for (int a = 0; a < count; ++a)
        for (int b = 0; b < count; ++b)
          if (!terms_.fixed[nodes[a]] && !terms_.fixed[nodes[b]] && nodes[b] <= nodes[a])
            outer_[factor_.offset[nodes[a]] + (nodes[b] - factor_.first[nodes[a]])].noalias() += u[a] * u[b].transpose();
    });
    points_diagonal_.resize(n_);
    for (size_t j = 0; j < n_; ++j) kronecker(outer(j, j), points_diagonal_[j]);
    diagonal_.resize(n_);
    gradient_.resize(Eigen::Index(kParams * n_));
    hs_.resize(gradient_.size());
  }

  // 1/2 the sum of squared weighted residuals at s; with `linearise`, also J^T J and J^T r.
  double evaluate(const State& s, bool linearise) {
    if (linearise) gradient_.setZero();
    double cost = 0;
    const double sr = std::sqrt(terms_.w_rot);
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
      if (!linearise) continue;
      if (terms_.fixed[j]) {
        diagonal_[j].setIdentity();  // with a zero gradient: no step
        continue;
      }
      diagonal_[j].noalias() = points_diagonal_[j] + J.transpose().lazyProduct(J);
      gradient_.segment<kParams>(Eigen::Index(kParams * j)).noalias() += J.transpose() * r;
    }
    pointTerms(s, [&](const uint32_t* nodes, const Eigen::Vector4d* u, int count, const Eigen::Vector3d& r) {
      cost += 0.5 * r.squaredNorm();
      if (!linearise) return;
      for (int a = 0; a < count; ++a) {
        if (terms_.fixed[nodes[a]]) continue;
        auto g = gradient_.segment<kParams>(Eigen::Index(kParams * nodes[a]));
        for (int i = 0; i < 3; ++i)
          for (int c = 0; c < 4; ++c) g[param(i, c)] += u[a][c] * r[i];
      }
    });
    return cost;
  }

  // Solves (H + lambda diag(H)) step = -g; false when not positive definite.
  bool step(double lambda, Eigen::VectorXd& out, double& model_decrease) {
    for (size_t j = 0; j < n_; ++j) {
      for (size_t k = factor_.first[j]; k < j; ++k) kronecker(outer(j, k), factor_.at(j, k));
      Block& D = factor_.at(j, j);
      D = diagonal_[j];
      for (int i = 0; i < kParams; ++i) D(i, i) += lambda * std::clamp(diagonal_[j](i, i), 1e-6, 1e32);
    }
    if (!factor(factor_, inverse_pivot_)) return false;
    out = -gradient_;
    substitute(factor_, out);
    // L(0) - L(step) = -step^T g - 1/2 step^T H step; H s from the diagonal blocks and, per
    // coordinate, the 4x4 blocks below the diagonal and their transposes.
    for (size_t j = 0; j < n_; ++j) {
      const Eigen::Index at = Eigen::Index(kParams * j);
      hs_.segment<kParams>(at).noalias() = diagonal_[j] * out.segment<kParams>(at);
    }
    for (size_t j = 0; j < n_; ++j)
      for (size_t k = factor_.first[j]; k < j; ++k) {
        const Eigen::Matrix4d& A = outer(j, k);
        for (int i = 0; i < 3; ++i) {
          const Eigen::Vector4d s_j = coordinate(out, j, i), s_k = coordinate(out, k, i);
          addCoordinate(hs_, j, i, A * s_k);
          addCoordinate(hs_, k, i, A.transpose() * s_j);
        }
      }
    model_decrease = -out.dot(gradient_) - 0.5 * out.dot(hs_);
    return true;
  }

 private:
  // Calls f(nodes, u, count, r) for each term that moves points (E_reg, E_con): its nodes, the
  // rows u of its Jacobian on them (see param) and its residual at s.
  template <class F>
  void pointTerms(const State& s, F&& f) const {
    const double sg = std::sqrt(terms_.w_reg), sc = std::sqrt(terms_.w_con);
    for (const auto& e : terms_.regularisation) {
      const Eigen::Vector3d& gj = terms_.positions[e.j];
      const Eigen::Vector3d& gk = terms_.positions[e.k];
      const Eigen::Vector3d r = sg * (s.R[e.j] * (gk - gj) + gj + s.t[e.j] - gk - s.t[e.k]);
      const uint32_t nodes[2] = {e.j, e.k};
      const Eigen::Vector4d u[2] = {pointRow(gk - gj, sg), Eigen::Vector4d(0, 0, 0, -sg)};
      f(nodes, u, 2, r);
    }
    for (const auto& c : terms_.constraints) {
      Eigen::Vector3d phi = Eigen::Vector3d::Zero();
      Eigen::Vector4d u[4];
      for (int a = 0; a < 4; ++a) {
        const Eigen::Vector3d& g = terms_.positions[c.node[size_t(a)]];
        const double w = c.weight[size_t(a)];
        phi += w * (s.R[c.node[size_t(a)]] * (c.source - g) + g + s.t[c.node[size_t(a)]]);
        u[a] = pointRow(c.source - g, sc * w);
      }
      f(c.node.data(), u, 4, Eigen::Vector3d(sc * (phi - c.target)));
    }
  }

  const Eigen::Matrix4d& outer(size_t j, size_t k) const { return outer_[factor_.offset[j] + (k - factor_.first[j])]; }

  const GraphTerms& terms_;
  size_t n_;
  // J^T J: the point terms' 4x4 blocks on the factor's profile, E_rot and those on the diagonal.
  std::vector<Eigen::Matrix4d, Eigen::aligned_allocator<Eigen::Matrix4d>> outer_;
  std::vector<Block, Eigen::aligned_allocator<Block>> points_diagonal_, diagonal_;
  Profile factor_;
  std::vector<Vec> inverse_pivot_;
  Eigen::VectorXd gradient_, hs_;
};

}  // namespace

GraphSolution solveGraph(const GraphTerms& terms, int max_iterations) {
  const size_t n = terms.positions.size();
  GraphSolution out;
  State s{std::vector<Eigen::Matrix3d>(n, Eigen::Matrix3d::Identity()), std::vector<Eigen::Vector3d>(n, Eigen::Vector3d::Zero())};
  State trial = s;
  System system(terms);
  double cost = system.evaluate(s, true);
  out.initial_cost = cost;
  // Levenberg-Marquardt with Nielsen's damping update, from a damping of 1e-4 (Ceres' default).
  double lambda = 1e-4, nu = 2;
  Eigen::VectorXd delta(Eigen::Index(kParams * n));
  bool usable = true;
  for (int it = 0; it < max_iterations && cost > 0; ++it) {
    double model_decrease = 0;
    if (!system.step(lambda, delta, model_decrease)) {
      lambda *= nu, nu *= 2;
      if (lambda > 1e32) usable = false;
      if (!usable) break;
      continue;
    }
    double step_norm = 0, x_norm = 0;
    for (size_t j = 0; j < n; ++j) {
      const auto d = delta.segment<kParams>(Eigen::Index(kParams * j));
      for (int i = 0; i < 9; ++i) trial.R[j](i / 3, i % 3) = s.R[j](i / 3, i % 3) + d[i];
      trial.t[j] = s.t[j] + d.tail<3>();
      step_norm += d.squaredNorm();
      x_norm += s.R[j].squaredNorm() + s.t[j].squaredNorm();
    }
    if (std::sqrt(step_norm) <= 1e-8 * (std::sqrt(x_norm) + 1e-8)) break;
    const double new_cost = system.evaluate(trial, false);
    const double rho = model_decrease > 0 ? (cost - new_cost) / model_decrease : -1;
    if (!(rho > 1e-3) || !std::isfinite(new_cost)) {
      lambda *= nu, nu *= 2;
      continue;
    }
    std::swap(s, trial);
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
