// The default M-step's linear algebra: its normal equations H δ = −g over the
// 6 variables (δμ_i, ω_i) of every component, kept as the kinematic tree's
// blocks, and their solve by block elimination along the tree.
//
// Every residual touches one component or a joint's two, so H(i, m) ≠ 0 only
// for i = m or a joint between i and m: H is the diagonal 6×6 blocks and one
// block per segment with its parent, O(K) storage (never the dense 6K×6K,
// 300 MB at K = 1024). Eliminating children before their parents (block
// Cholesky, Schur complement into the parent) creates no fill-in, so a solve
// costs O(K·6³), not the dense O((6K)³).
#pragma once

#include <kcgmm/core/model.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <vector>

namespace kcgmm {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// H δ = −g with H as the tree's blocks: diagonal[i] = H(i, i) and
// to_parent[c] = H(c, parent of c) (zero for a root).
struct NormalEquations {
  std::vector<Mat6> diagonal;
  std::vector<Mat6> to_parent;
  Eigen::VectorXd g;

  // Zeroes everything for K components (keeps the storage).
  void reset(int K);
  // Adds a residual r with Jacobians Ja (wrt component a's 6 variables) and Jb
  // (b's), b a's child in the tree: JᵀJ into the blocks, Jᵀr into g.
  // (Each product is formed in a Mat6 first: the sums' order is part of the result.)
  template <int D>
  void add_pair(int a, int b, const Eigen::Matrix<double, D, 1>& r, const Eigen::Matrix<double, D, 6>& Ja,
                const Eigen::Matrix<double, D, 6>& Jb) {
    add_diagonal(a, Ja.transpose() * Ja);
    add_diagonal(b, Jb.transpose() * Jb);
    const Mat6 Hab = Ja.transpose() * Jb;
    to_parent[b] += Hab.transpose();
    g.segment<6>(6 * a) += Ja.transpose() * r;
    g.segment<6>(6 * b) += Jb.transpose() * r;
  }
  void add_diagonal(int i, const Mat6& block) { diagonal[i] += block; }
  // H's diagonal, as a vector, into d.
  void diagonal_vector(Eigen::VectorXd& d) const;
};

// Solves (H + diag(shift)) δ = −g along a model's tree. Built once per model
// (the tree is the model's, KinematicTree); its factors and scratch are kept
// from one solve to the next.
class TreeSolver {
 public:
  // Throws OptionError when the model's joints are not a forest (a segment
  // with two parents, a cycle): the blocks above would not hold H.
  explicit TreeSolver(const Model& model);

  // δ into `delta`; false (delta unspecified) when a pivot block is not
  // positive definite.
  bool solve(const NormalEquations& H, const Eigen::VectorXd& shift, Eigen::VectorXd& delta);

 private:
  int K_;
  std::vector<int> parent_;  // the model's KinematicTree::parent
  std::vector<int> order_;   // its segment_order: roots first
  std::vector<Eigen::LLT<Mat6>> factor_;
  std::vector<Mat6> work_;  // the diagonal blocks being eliminated
  Eigen::VectorXd b_;       // the right-hand side being eliminated
};

}  // namespace kcgmm
