#include "fit/tree_solver.hpp"
#include "model/testing.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <random>

using namespace kcgmm;

namespace {

// Normal equations of random residuals: one 6-dim residual per component, one
// 3-dim per joint (head, tail), as the M-step adds them.
NormalEquations random_equations(const Model& m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n;
  auto random = [&](auto M) {
    for (int r = 0; r < M.rows(); ++r)
      for (int c = 0; c < M.cols(); ++c) M(r, c) = n(rng);
    return M;
  };
  NormalEquations H;
  H.reset(m.num_segments());
  for (int i = 0; i < m.num_segments(); ++i) {
    const Mat6 J = random(Mat6());
    H.add_diagonal(i, J.transpose() * J);
    H.g.segment<6>(6 * i) += random(Vec6());
  }
  for (const Joint& J : m.joints)
    H.add_pair<3>(J.head, J.tail, random(Eigen::Vector3d()), random(Eigen::Matrix<double, 3, 6>()),
                  random(Eigen::Matrix<double, 3, 6>()));
  return H;
}

// The same H written out densely, for an independent solve.
Eigen::MatrixXd dense(const Model& m, const NormalEquations& H) {
  const int K = m.num_segments();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6 * K, 6 * K);
  for (int i = 0; i < K; ++i) A.block<6, 6>(6 * i, 6 * i) = H.diagonal[i];
  for (const Joint& J : m.joints) {
    A.block<6, 6>(6 * J.tail, 6 * J.head) = H.to_parent[J.tail];
    A.block<6, 6>(6 * J.head, 6 * J.tail) = H.to_parent[J.tail].transpose();
  }
  return A;
}

void expect_dense_solution(const Model& m, unsigned seed) {
  const NormalEquations H = random_equations(m, seed);
  const Eigen::VectorXd shift = Eigen::VectorXd::Constant(6 * m.num_segments(), 0.1);
  Eigen::MatrixXd A = dense(m, H);
  A.diagonal() += shift;
  const Eigen::VectorXd reference = A.llt().solve(-H.g);
  TreeSolver solver(m);
  Eigen::VectorXd delta;
  for (int again = 0; again < 2; ++again) {  // the kept factors do not leak into the next solve
    ASSERT_TRUE(solver.solve(H, shift, delta));
    EXPECT_LT((delta - reference).norm(), 1e-9 * reference.norm()) << m.name;
  }
}

}  // namespace

TEST(TreeSolver, SolvesTheBlockTreeSystemAsADenseCholeskyDoes) {
  expect_dense_solution(test_models::chain_model(), 1);
  expect_dense_solution(load_model("models/hand.yaml"), 2);  // a palm with five chains
  expect_dense_solution(load_model("models/body.yaml"), 3);  // a torso with limbs and a head
  Model blobs;                                               // no joints: K independent 6×6 systems
  blobs.name = "blobs";
  blobs.segments.resize(4);
  blobs.compute_tree();
  expect_dense_solution(blobs, 4);
}

TEST(TreeSolver, AnIndefinitePivotIsReportedNotSolved) {
  const Model m = test_models::chain_model();
  NormalEquations H = random_equations(m, 5);
  H.diagonal[2] = -Mat6::Identity();
  TreeSolver solver(m);
  Eigen::VectorXd delta;
  EXPECT_FALSE(solver.solve(H, Eigen::VectorXd::Zero(6 * m.num_segments()), delta));
}

TEST(TreeSolver, JointsThatAreNoForestAreRefused) {
  Model m = test_models::chain_model();
  m.joints[2].tail = 2;  // b with two parents
  m.compute_tree();
  EXPECT_THROW(TreeSolver{m}, OptionError);
}
