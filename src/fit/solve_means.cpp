#include "fit/m_steps.hpp"

#include <Eigen/SparseCholesky>

#include <algorithm>
#include <atomic>
#include <cstdio>

namespace kcgmm {

void update_weights(const SufficientStatistics& stats, Pose& pose) {
  const double N = static_cast<double>(stats.num_points);
  if (N <= 0) return;
  double total = 0;
  for (std::size_t i = 0; i < pose.components.size(); ++i) {
    pose.components[i].pi = std::max(stats.components[i].N / N, 1e-8);  // eq. 12
    total += pose.components[i].pi;
  }
  for (auto& c : pose.components) c.pi /= total;
}

namespace {

// A's entries (as triplets, in a fixed order) and b into `system`.
void assemble_entries(const Model& model, const SufficientStatistics& stats, const Pose& pose, double w,
                      MeanSystem& system) {
  const int K = model.num_segments();
  std::vector<Eigen::Triplet<double>>& triplets = system.triplets;
  triplets.clear();
  triplets.reserve(9 * (K + 4 * model.num_joints()));
  Eigen::VectorXd& b = system.b;
  b.setZero(3 * K);
  std::vector<Mat3>& diagonal = system.diagonal;
  diagonal.resize(K);
  for (int i = 0; i < K; ++i) {
    const auto& c = pose.components[i];
    const Mat3 P = precision(model.segments[i], c);
    diagonal[i] = stats.components[i].N * P;
    b.segment<3>(3 * i) = P * stats.components[i].s;
  }
  std::vector<bool>& joined = system.joined;
  joined.assign(K, false);
  if (w > 0) {
    for (const Joint& J : model.joints) {
      const double S = w / (J.sigma_position * J.sigma_position);  // S_im = Σ_cs⁻¹
      const int i = J.head, m = J.tail;
      const Vec3 p_i = pose.components[i].R * J.a_head, p_m = pose.components[m].R * J.a_tail;
      diagonal[i] += S * Mat3::Identity();
      diagonal[m] += S * Mat3::Identity();
      for (int k = 0; k < 3; ++k) {
        triplets.emplace_back(3 * i + k, 3 * m + k, -S);
        triplets.emplace_back(3 * m + k, 3 * i + k, -S);
      }
      b.segment<3>(3 * i) += S * (p_m - p_i);
      b.segment<3>(3 * m) += S * (p_i - p_m);
      joined[i] = joined[m] = true;
    }
  }
  for (int i = 0; i < K; ++i) {
    // A component with no data and no joint has no information: hold it in place.
    if (!joined[i] && stats.components[i].N < 1e-9) {
      diagonal[i] += Mat3::Identity();
      b.segment<3>(3 * i) += pose.components[i].mu;
    }
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) triplets.emplace_back(3 * i + r, 3 * i + c, diagonal[i](r, c));
  }
}

}  // namespace

void assemble_mean_system(const Model& model, const SufficientStatistics& stats, const Pose& pose, double w,
                          Eigen::SparseMatrix<double>& A, Eigen::VectorXd& b) {
  MeanSystem system;
  assemble_entries(model, stats, pose, w, system);
  const int K = model.num_segments();
  A.resize(3 * K, 3 * K);
  A.setFromTriplets(system.triplets.begin(), system.triplets.end());
  b = std::move(system.b);
}

void solve_means(const Model& model, const SufficientStatistics& stats, Pose& pose, double w, MeanSystem& system) {
  assemble_entries(model, stats, pose, w, system);
  const auto& triplets = system.triplets;
  Eigen::SparseMatrix<double>& A = system.A;
  const Eigen::Index n = 3 * model.num_segments();
  // The pattern depends on the model and on whether the joints couple the
  // means (w > 0) only: built and analysed (AMD ordering, elimination tree)
  // once; later calls write the values in place and factorise.
  if (!system.analysed || system.coupled != (w > 0) || A.rows() != n) {
    A.resize(n, n);
    A.setFromTriplets(triplets.begin(), triplets.end());
    system.slot.resize(triplets.size());
    for (std::size_t t = 0; t < triplets.size(); ++t)
      system.slot[t] = &A.coeffRef(triplets[t].row(), triplets[t].col()) - A.valuePtr();
    system.solver.analyzePattern(A);
    system.analysed = true;
    system.coupled = w > 0;
  }
  // Duplicates (two joints between one pair of segments) summed in triplet
  // order, as setFromTriplets does.
  double* values = A.valuePtr();
  std::fill(values, values + A.nonZeros(), 0.0);
  for (std::size_t t = 0; t < triplets.size(); ++t) values[system.slot[t]] += triplets[t].value();
  system.solver.factorize(A);
  // A is SPD by construction; a failure means non-finite statistics or a pose
  // far out of range. The means are kept, and said so once per run (a failing
  // sequence would otherwise print it every iteration of every frame).
  const bool factored = system.solver.info() == Eigen::Success;
  const Eigen::VectorXd mu = factored ? Eigen::VectorXd(system.solver.solve(system.b)) : Eigen::VectorXd();
  if (!factored || !mu.allFinite()) {
    static std::atomic<bool> warned{false};
    if (!warned.exchange(true))
      std::fprintf(
          stderr, "kcgmm: warning: eq. 16: %s; the means were kept (reported once per run)\n",
          factored ? "the mean system's solution is not finite" : "the LDLT factorisation of the mean system failed");
    return;
  }
  for (int i = 0; i < model.num_segments(); ++i) pose.components[i].mu = mu.segment<3>(3 * i);
}

void solve_means(const Model& model, const SufficientStatistics& stats, Pose& pose, double w) {
  MeanSystem system;
  solve_means(model, stats, pose, w, system);
}

}  // namespace kcgmm
