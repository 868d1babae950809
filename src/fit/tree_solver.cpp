#include "fit/tree_solver.hpp"

#include <kcgmm/core/error.hpp>

namespace kcgmm {

void NormalEquations::reset(int K) {
  g.setZero(6 * K);
  diagonal.assign(K, Mat6::Zero());
  to_parent.assign(K, Mat6::Zero());
}

void NormalEquations::diagonal_vector(Eigen::VectorXd& d) const {
  d.resize(6 * static_cast<Eigen::Index>(diagonal.size()));
  for (std::size_t i = 0; i < diagonal.size(); ++i) d.segment<6>(6 * i) = diagonal[i].diagonal();
}

TreeSolver::TreeSolver(const Model& model) : K_(model.num_segments()) {
  const KinematicTree& tree = model.tree();
  if (!tree.forest)
    throw OptionError("model '" + model.name +
                      "': the default M-step needs joints that form a forest (each segment at most one parent, no "
                      "cycle); Model::validate says which joint is wrong");
  parent_ = tree.parent;
  order_ = tree.segment_order;
  factor_.resize(K_);
  work_.resize(K_);
}

bool TreeSolver::solve(const NormalEquations& H, const Eigen::VectorXd& shift, Eigen::VectorXd& delta) {
  std::vector<Mat6>& A = work_;
  b_ = -H.g;
  for (int i = 0; i < K_; ++i) {
    A[i] = H.diagonal[i];
    A[i].diagonal() += shift.segment<6>(6 * i);
  }
  for (auto it = order_.rbegin(); it != order_.rend(); ++it) {  // leaves first
    const int c = *it, p = parent_[c];
    factor_[c].compute(A[c]);
    if (factor_[c].info() != Eigen::Success) return false;
    if (p < 0) continue;
    const Mat6& block = H.to_parent[c];  // H(c, p)
    const Mat6 X = factor_[c].solve(block);
    A[p] -= block.transpose() * X;
    b_.segment<6>(6 * p) -= X.transpose() * b_.segment<6>(6 * c);
  }
  delta.resize(6 * K_);
  for (int c : order_) {  // roots first
    Vec6 rhs = b_.segment<6>(6 * c);
    if (parent_[c] >= 0) rhs -= H.to_parent[c] * delta.segment<6>(6 * parent_[c]);
    delta.segment<6>(6 * c) = factor_[c].solve(rhs);
  }
  return true;
}

}  // namespace kcgmm
