// The default M-step: Levenberg–Marquardt over every (μ_i, R_i) at once.
//
// For fixed responsibilities the M-step objective is an exact sum of squares
// E = ½ Σ ‖r‖² = −Q + const (prior.hpp), built from the statistics alone:
//   data, per component i (C_i = Σ_k l_k l_kᵀ the centred scatter, ȳ_i = s_i/N_i):
//     r_k = Λ^{-½} R_iᵀ l_k  (k = 1..3),   r_0 = √N_i Λ^{-½} R_iᵀ (ȳ_i − μ_i);
//   constraints, whitened: √(w)/σ_s c_s, √(w)/σ_a c_h, √(w)/σ_a c_r;
//   joint limits (joint_limits.hpp), when on: e_k/σ_lim for each angle out of range;
//   temporal prior, when on: (μ_i − μ_i^anchor)/σ_t.
// Rotations move on SO(3), R ← R exp(ω̂), so there is no gimbal lock; the
// normal equations are assembled block by block (each residual touches one or
// two components) and solved by block elimination along the tree (TreeSolver).
#include "fit/constraints.hpp"
#include "fit/m_steps.hpp"
#include "fit/prior.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace kcgmm {

namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

struct DataFactor {
  Eigen::Matrix3d L;  // columns l_k with C = L Lᵀ
  Vec3 mean = Vec3::Zero();
  double sqrt_N = 0;
};

DataFactor data_factor(const ComponentStatistics& st) {
  DataFactor f;
  f.L.setZero();
  if (st.N <= 1e-12) return f;
  f.mean = st.s / st.N;
  const Mat3 C = st.S - st.s * st.s.transpose() / st.N;
  Eigen::SelfAdjointEigenSolver<Mat3> eig;
  eig.computeDirect(0.5 * (C + C.transpose()));
  for (int k = 0; k < 3; ++k) f.L.col(k) = std::sqrt(std::max(eig.eigenvalues()[k], 0.0)) * eig.eigenvectors().col(k);
  f.sqrt_N = std::sqrt(st.N);
  return f;
}

// The normal equations H δ = −g. When the joints form a forest (every
// constraint joins a segment to its parent) H is kept as its non-zero blocks:
// the diagonal ones and, per segment, the block with its parent, H(c, parent);
// otherwise dense. The blocks hold the same sums in the same order as the
// dense matrix would.
struct NormalEquations {
  bool tree = false;
  std::vector<Mat6> diagonal;   // H(i, i)        (tree)
  std::vector<Mat6> to_parent;  // H(c, parent c) (tree)
  Eigen::MatrixXd dense;        // H              (not a tree)
  Eigen::VectorXd g;

  void reset(int K) {
    g.setZero(6 * K);
    if (tree) {
      diagonal.assign(K, Mat6::Zero());
      to_parent.assign(K, Mat6::Zero());
    } else {
      dense.setZero(6 * K, 6 * K);
    }
  }
  Eigen::Block<Eigen::MatrixXd, 6, 6> dense_block(int a, int b) { return dense.block<6, 6>(6 * a, 6 * b); }
  void add_diagonal(int i, const Mat6& block) {
    if (tree)
      diagonal[i] += block;
    else
      dense_block(i, i) += block;
  }
  // H's diagonal, as a vector.
  Eigen::VectorXd diagonal_vector() const {
    if (!tree) return dense.diagonal();
    Eigen::VectorXd d(6 * diagonal.size());
    for (std::size_t i = 0; i < diagonal.size(); ++i) d.segment<6>(6 * i) = diagonal[i].diagonal();
    return d;
  }
};

// Adds a residual r with Jacobians Ja (wrt component a's 6 variables) and Jb
// (b's); in a tree b is a's child.
template <int D>
void add_pair(NormalEquations& H, int a, int b, const Eigen::Matrix<double, D, 1>& r,
              const Eigen::Matrix<double, D, 6>& Ja, const Eigen::Matrix<double, D, 6>& Jb) {
  H.add_diagonal(a, Ja.transpose() * Ja);
  H.add_diagonal(b, Jb.transpose() * Jb);
  const Mat6 Hab = Ja.transpose() * Jb;
  if (H.tree) {
    H.to_parent[b] += Hab.transpose();
  } else {
    H.dense_block(a, b) += Hab;
    H.dense_block(b, a) += Hab.transpose();
  }
  H.g.segment<6>(6 * a) += Ja.transpose() * r;
  H.g.segment<6>(6 * b) += Jb.transpose() * r;
}

// Normal equations H δ = −g of E at `pose`.
void linearise(const Model& model, const std::vector<DataFactor>& factors, const Pose& pose, double w,
               double limit_sigma, const Pose* anchor, double temporal_sigma, NormalEquations& H) {
  const int K = model.num_segments();
  H.reset(K);
  Eigen::VectorXd& g = H.g;
  for (int i = 0; i < K; ++i) {
    const auto& c = pose.components[i];
    const DataFactor& f = factors[i];
    const Vec3 iw = model.segments[i].lambda.cwiseInverse().cwiseSqrt();  // Λ^{-½}
    const Mat3 Rt = c.R.transpose();
    Mat6 Hi = Mat6::Zero();
    Vec6 gi = Vec6::Zero();
    for (int k = 0; k < 3; ++k) {  // r_k: rotation only; ∂/∂ω (Rᵀ l) = hat(Rᵀ l)
      const Vec3 u = Rt * f.L.col(k);
      const Vec3 r = iw.cwiseProduct(u);
      const Mat3 Jw = iw.asDiagonal() * so3::hat(u);
      Hi.block<3, 3>(3, 3) += Jw.transpose() * Jw;
      gi.segment<3>(3) += Jw.transpose() * r;
    }
    if (f.sqrt_N > 0) {  // r_0
      const Vec3 u = Rt * (f.mean - c.mu);
      const Vec3 r = f.sqrt_N * iw.cwiseProduct(u);
      Eigen::Matrix<double, 3, 6> J;
      J.leftCols<3>() = -f.sqrt_N * iw.asDiagonal() * Rt;
      J.rightCols<3>() = f.sqrt_N * iw.asDiagonal() * so3::hat(u);
      Hi += J.transpose() * J;
      gi += J.transpose() * r;
    }
    H.add_diagonal(i, Hi);
    g.segment<6>(6 * i) += gi;
  }
  if (anchor && temporal_sigma > 0) {  // r = (μ_i − μ_i^anchor)/σ_t, ∂r/∂μ_i = I/σ_t
    const double s = 1.0 / temporal_sigma;
    for (int i = 0; i < K; ++i) {
      Mat6 t = Mat6::Zero();
      t.diagonal().head<3>().setConstant(s * s);
      H.add_diagonal(i, t);
      g.segment<3>(6 * i) += s * s * (pose.components[i].mu - anchor->components[i].mu);
    }
  }
  // Each constraint (whitened) touches its head and tail. The limits go in
  // before the joint constraints: the sums' order is part of the result.
  auto add = [&](int, const auto& c) {
    const auto r = c.whitened();
    add_pair<std::decay_t<decltype(c)>::dim>(H, c.head(), c.tail(), r.r, r.J_head, r.J_tail);
  };
  for_each_constraint(model, pose, {.limit_sigma = limit_sigma}, add);
  for_each_constraint(model, pose, {.weight = w}, add);
}

// The normal equations have the sparsity of the kinematic tree: block (i, m) is
// non-zero only when a joint connects i and m. Eliminating children before their
// parents (block Cholesky, Schur complement into the parent) creates no fill-in,
// so a solve costs O(K·6³) instead of the dense O((6K)³) — the dense 96×96 LLT and
// its copies were most of a hand M-step. Falls back to the dense solve when the
// joints are not a forest (a segment with two parents, a cycle).
class TreeSolver {
 public:
  explicit TreeSolver(const Model& model) : K_(model.num_segments()), parent_(K_, -1) {
    std::vector<std::vector<int>> children(K_);
    for (const Joint& J : model.joints) {
      if (parent_[J.tail] >= 0 || J.head == J.tail) return;  // not a forest: dense
      parent_[J.tail] = J.head;
      children[J.head].push_back(J.tail);
    }
    for (int i = 0; i < K_; ++i)  // roots first, then breadth first
      if (parent_[i] < 0) order_.push_back(i);
    for (std::size_t k = 0; k < order_.size(); ++k)
      for (int c : children[order_[k]]) order_.push_back(c);
    if (static_cast<int>(order_.size()) != K_) order_.clear();  // a cycle: dense
    factor_.resize(K_);
    block_.resize(K_);
  }

  // Block storage (NormalEquations::tree) exactly when the solve is by tree.
  bool tree() const { return !order_.empty(); }

  // Solves (H + diag(shift)) δ = −g.
  Eigen::VectorXd solve(const NormalEquations& H, const Eigen::VectorXd& shift) {
    if (!H.tree) {
      Eigen::MatrixXd A = H.dense;
      A.diagonal() += shift;
      return A.llt().solve(-H.g);
    }
    std::vector<Mat6>& A = work_;
    A.resize(K_);
    Eigen::VectorXd b = -H.g;
    for (int i = 0; i < K_; ++i) {
      A[i] = H.diagonal[i];
      A[i].diagonal() += shift.segment<6>(6 * i);
    }
    for (auto it = order_.rbegin(); it != order_.rend(); ++it) {  // leaves first
      const int c = *it, p = parent_[c];
      factor_[c].compute(A[c]);
      if (factor_[c].info() != Eigen::Success) return Eigen::VectorXd::Constant(6 * K_, NAN);
      if (p < 0) continue;
      block_[c] = H.to_parent[c];
      const Mat6 X = factor_[c].solve(block_[c]);
      A[p] -= block_[c].transpose() * X;
      b.segment<6>(6 * p) -= X.transpose() * b.segment<6>(6 * c);
    }
    Eigen::VectorXd delta(6 * K_);
    for (int c : order_) {  // roots first
      Vec6 rhs = b.segment<6>(6 * c);
      if (parent_[c] >= 0) rhs -= block_[c] * delta.segment<6>(6 * parent_[c]);
      delta.segment<6>(6 * c) = factor_[c].solve(rhs);
    }
    return delta;
  }

 private:
  int K_;
  std::vector<int> parent_, order_;
  std::vector<Eigen::LLT<Mat6>> factor_;
  std::vector<Mat6> block_;  // H(c, parent(c))
  std::vector<Mat6> work_;   // the diagonal blocks being eliminated
};

Pose retract(const Pose& pose, const Eigen::VectorXd& delta) {
  Pose p = pose;
  for (std::size_t i = 0; i < p.components.size(); ++i) {
    p.components[i].mu += delta.segment<3>(6 * i);
    p.components[i].R = p.components[i].R * so3::exp(delta.segment<3>(6 * i + 3));
  }
  return p;
}

}  // namespace

double temporal_log_prior(const Pose& pose, const Pose* anchor, double sigma) {
  if (!anchor || !(sigma > 0)) return 0.0;
  double total = 0;
  for (std::size_t i = 0; i < pose.components.size(); ++i)
    total += (pose.components[i].mu - anchor->components[i].mu).squaredNorm();
  return -0.5 * total / (sigma * sigma);
}

int gauss_newton_m_step(const Model& model, const SufficientStatistics& stats, Pose& pose, const EmOptions& options,
                        const Pose* anchor) {
  const double w = options.constraint_weight;
  if (options.update_weights) update_weights(stats, pose);
  const int K = model.num_segments();
  std::vector<DataFactor> factors(K);
  for (int i = 0; i < K; ++i) factors[i] = data_factor(stats.components[i]);

  const double limit_sigma = options.effective_joint_limit_sigma();
  auto objective = [&](const Pose& p) {
    return m_step_objective(model, stats, p, w) + joint_limit_log_prior(model, p, limit_sigma) +
           temporal_log_prior(p, anchor, options.temporal_sigma);
  };
  double q = objective(pose);
  double lambda = 1e-6;
  int accepted = 0;
  TreeSolver solver(model);
  NormalEquations H;
  H.tree = solver.tree();
  for (int step = 0; step < options.gauss_newton_steps; ++step) {
    linearise(model, factors, pose, w, limit_sigma, anchor, options.temporal_sigma, H);
    const Eigen::VectorXd h = H.diagonal_vector();
    const Eigen::VectorXd diag = h.cwiseMax(1e-9 * std::max(1.0, h.maxCoeff()));
    bool improved = false;
    for (int tries = 0; tries < 12; ++tries) {
      const Eigen::VectorXd delta = solver.solve(H, lambda * diag);
      if (!delta.allFinite()) {
        lambda *= 10;
        continue;
      }
      const Pose trial = retract(pose, delta);
      const double q_trial = objective(trial);
      if (q_trial >= q) {
        const bool tiny = q_trial - q <= 1e-12 * std::abs(q);
        pose = trial;
        q = q_trial;
        lambda = std::max(lambda / 4, 1e-9);
        improved = !tiny;
        ++accepted;
        break;
      }
      lambda *= 8;
    }
    if (!improved) break;
  }
  for (auto& c : pose.components) c.R = so3::project(c.R);  // remove round-off drift
  return accepted;
}

}  // namespace kcgmm
