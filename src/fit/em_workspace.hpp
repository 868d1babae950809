// The EM workspace: Pinocchio's Data for our Model. Everything the M-steps
// would otherwise rebuild at every EM iteration, built for one model and kept
// across the iterations of a fit and across the frames of a track() run:
//  * eq. 16's sparse 3K×3K system: its sparsity pattern, where each entry
//    lives in it, and its symbolic LDLᵀ factorisation (analyzePattern once,
//    factorize per iteration);
//  * the default M-step's normal equations as tree blocks (tree_solver.hpp:
//    O(K), never the dense 6K×6K), the tree solver with its factors, the data
//    factors and the step's vectors and trial pose.
// Using a workspace changes no result: it holds scratch and structure only,
// never state carried from one M-step into the next.
#pragma once

#include "fit/tree_solver.hpp"

#include <kcgmm/core/fit.hpp>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <array>
#include <optional>
#include <vector>

namespace kcgmm {

// Eq. 16's system A μ = b (m_steps.hpp: assemble_mean_system) and its solver.
struct MeanSystem {
  std::vector<Eigen::Triplet<double>> triplets;  // A's entries in assembly order
  Eigen::VectorXd b;
  Eigen::SparseMatrix<double> A;
  std::vector<Eigen::Index> slot;  // triplets[t]'s place in A.valuePtr()
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  bool analysed = false;       // A's pattern is built and solver has analysed it
  bool coupled = false;        // ... with the joints' blocks (w > 0): the pattern's only variable
  std::vector<Mat3> diagonal;  // scratch: A's diagonal blocks
  std::vector<bool> joined;    // scratch: segments touched by a joint
};

// The Cholesky-like factor of one component's centred scatter (C = L Lᵀ) and
// its mean: the data residuals of the default M-step.
struct DataFactor {
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();  // columns l_k
  Vec3 mean = Vec3::Zero();
  double sqrt_N = 0;
};

struct GaussNewtonWorkspace {
  std::optional<TreeSolver> solver;  // built at the first default M-step
  std::vector<DataFactor> factors;
  NormalEquations H;
  Eigen::VectorXd h, diag, shift, delta;
  Pose trial;
};

class EmWorkspace {
 public:
  explicit EmWorkspace(const Model& model);
  // Throws OptionError unless this workspace was built for a model of these
  // segments and joints (O(K)).
  void check(const Model& model) const;

  MeanSystem means;
  GaussNewtonWorkspace gauss_newton;

 private:
  int segments_;
  std::vector<std::array<int, 2>> joints_;  // (head, tail) of each joint
};

// fit() (fit.hpp) with the caller's workspace: the same result as a fresh one.
EmReport fit(const Model& model, const PointSet& points, Pose& pose, const EmOptions& options, EmWorkspace& workspace);

}  // namespace kcgmm
