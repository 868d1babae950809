// Speed measurement of EM on a plain Gaussian mixture (issue 5): what `kcgmm bench`
// and scripts/bench-sklearn.py run.
//
// A blob problem is K elongated Gaussian blobs (random centres, orientations and
// cylinder shapes, deterministic from a seed) with N points drawn from them, and a
// model of K segments WITHOUT joints: EM on it is an ordinary Gaussian mixture
// whose covariances are R_i Λ_i R_iᵀ with fixed shapes Λ_i, so its cost per
// iteration compares with scikit-learn's GaussianMixture on the same points.
// (The model is not a kinematic tree, so Model::validate would refuse it; EM and
// both M-steps do not need one.)
#pragma once

#include <kcgmm/core/fit.hpp>
#include <kcgmm/core/model.hpp>
#include <kcgmm/core/points.hpp>
#include <kcgmm/core/pose.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

namespace kcgmm {

struct BlobOptions {
  std::size_t points = 100'000;  // N, at most 50 000 000
  int components = 16;           // K, 1..1024
  std::uint64_t seed = 1;
  // Throws OptionError naming the field.
  void validate() const;
};

struct BlobProblem {
  Model model;      // K cylinder segments, no joints
  PointSet points;  // N points, blob i gets N/K of them (the first N mod K one more)
  Pose truth;       // the mixture the points were drawn from
  Pose start;       // where EM starts: truth moved by ~1 cm and ~6°, equal weights
};

BlobProblem make_blob_problem(const BlobOptions& options = {});

struct EmBenchOptions {
  int iterations = 10;  // EM iterations timed (each: M-step, then E-step with statistics)
  int threads = 0;      // 0: all hardware threads
  MStep m_step = MStep::gauss_newton;
  void validate() const;
};

struct EmBenchResult {
  std::size_t points = 0;
  int components = 0;
  int iterations = 0;
  int threads = 0;                   // the number actually used
  std::string instruction_set;       // the E-step clone running here: avx512, avx2, sse4.2
  double ms_per_iteration = 0;       // E-step + statistics + M-step, mean over the iterations
  double best_ms_per_iteration = 0;  // the fastest iteration: on a shared, loaded machine
                                     // the closest to the idle machine's time
  double e_step_ms = 0;              // per iteration
  double m_step_ms = 0;              // per iteration
  double ns_per_pair = 0;            // ms_per_iteration / (N K)
  double log_likelihood_start = 0, log_likelihood_end = 0;
  double max_center_error = 0;  // max_i ‖μ_i − μ_i(truth)‖ at the end (m)
};

// Runs `iterations` EM iterations from problem.start (one untimed E-step first).
EmBenchResult benchmark_em(const BlobProblem& problem, const EmBenchOptions& options = {});

std::string to_json(const EmBenchResult& result);

// Writes `points` as a NumPy .npy file, float32 array of shape (N, 3).
void write_points_npy(const std::string& path, const PointSet& points);

// The process's peak resident set size so far (bytes, getrusage), 0 if unknown.
std::size_t peak_resident_bytes();

}  // namespace kcgmm
