// EM for one frame (sec. 3): E-step (eq. 9) → M-step → until the penalised
// log-likelihood F (eq. 6/8) changes by less than tolerance·|F|.
#include "fit/e_step.hpp"
#include "fit/em_workspace.hpp"
#include "fit/joint_limits.hpp"
#include "fit/m_steps.hpp"
#include "fit/outlier.hpp"
#include "fit/prior.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/fit.hpp>
#include <kcgmm/core/rotation.hpp>

#include <chrono>
#include <cmath>
#include <sstream>

namespace kcgmm {

const char* to_string(MStep m) { return m == MStep::paper ? "paper" : "default"; }

const char* to_string(Acceleration a) { return a == Acceleration::squarem ? "squarem" : "none"; }

Acceleration parse_acceleration(const std::string& name) {
  if (name == "squarem") return Acceleration::squarem;
  if (name == "none" || name == "off") return Acceleration::none;
  throw OptionError("unknown EM acceleration '" + name + "' (expected 'squarem' or 'none')");
}

MStep parse_m_step(const std::string& name) {
  if (name == "paper") return MStep::paper;
  if (name == "default" || name == "gauss-newton" || name == "gauss_newton") return MStep::gauss_newton;
  throw OptionError("unknown M-step '" + name + "' (expected 'paper' or 'default')");
}

std::string EmOptions::validate() const {
  if (max_iterations < 1) return "max_iterations must be at least 1";
  if (!(tolerance >= 0) || !std::isfinite(tolerance)) return "tolerance must be a finite number >= 0";
  if (!(constraint_weight >= 0) || !std::isfinite(constraint_weight)) return "constraint_weight must be >= 0";
  if (threads < 0) return "threads must be >= 0";
  if (paper_orientation_steps < 1) return "paper_orientation_steps must be at least 1";
  if (gauss_newton_steps < 1) return "gauss_newton_steps must be at least 1";
  if (!(joint_limit_sigma >= 0) || !std::isfinite(joint_limit_sigma))
    return "joint_limit_sigma must be a finite number >= 0";
  if (!(temporal_sigma >= 0) || !std::isfinite(temporal_sigma)) return "temporal_sigma must be a finite number >= 0";
  if (!(parameter_tolerance >= 0) || !std::isfinite(parameter_tolerance))
    return "parameter_tolerance must be a finite number >= 0";
  if (!(outlier_weight >= 0 && outlier_weight < 1)) return "outlier_weight must be in [0, 1)";
  if (estimate_outlier_weight && outlier_weight == 0)
    return "estimate_outlier_weight needs a start outlier_weight > 0 (0 turns the outlier off)";
  return {};
}

ObjectiveTerms penalized_log_likelihood(const Model& model, const PointSet& points, const Pose& pose,
                                        double constraint_weight, int threads, double joint_limit_sigma) {
  ObjectiveTerms t;
  t.log_likelihood = e_step(model, points, pose, threads).log_likelihood;
  t.log_prior = log_prior(model, pose, constraint_weight) + joint_limit_log_prior(model, pose, joint_limit_sigma);
  return t;
}

EmReport fit(const Model& model, const PointSet& points, Pose& pose, const EmOptions& options) {
  EmWorkspace workspace(model);
  return fit(model, points, pose, options, workspace);
}

EmReport fit(const Model& model, const PointSet& points, Pose& pose, const EmOptions& options, EmWorkspace& workspace) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("EM options: " + why);
  if (pose.components.size() != model.segments.size())
    throw OptionError("pose has " + std::to_string(pose.components.size()) + " components, model '" + model.name +
                      "' has " + std::to_string(model.segments.size()));
  check_finite(points);
  workspace.check(model);
  EmReport report;
  const double w = options.constraint_weight;
  const double limit_sigma = options.effective_joint_limit_sigma();
  const double temporal_sigma = options.m_step == MStep::gauss_newton ? options.temporal_sigma : 0.0;
  const Pose anchor = pose;
  auto prior = [&](const Pose& p) {
    return log_prior(model, p, w) + joint_limit_log_prior(model, p, limit_sigma) +
           temporal_log_prior(p, &anchor, temporal_sigma);
  };
  OutlierComponent outlier;
  outlier.weight = options.effective_outlier_weight();
  const bool estimate_outlier = outlier.on() && options.estimate_outlier_weight;
  if (outlier.on()) outlier.volume = occupied_box_volume(points);
  auto finish = [&](const SufficientStatistics& stats) {
    report.log_likelihood = stats.log_likelihood;
    if (outlier.on()) {
      report.outlier_weight = outlier.weight;
      report.outlier_volume = outlier.volume;
      report.outlier_share = stats.num_points > 0 ? stats.outlier_N / double(stats.num_points) : 0.0;
    }
    report.log_prior = prior(pose);
    report.objective = report.log_likelihood + report.log_prior;
    report.residuals = joint_residuals(model, pose);
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  if (points.empty()) {
    report.warnings.push_back("empty frame: no points; pose unchanged");
    finish(SufficientStatistics{});
    return report;
  }

  // One EM state: the parameters, their E-step and F there.
  struct State {
    Pose pose;
    OutlierComponent outlier;
    SufficientStatistics stats;
    double f = 0;
  };
  auto evaluate = [&](State& s) {
    s.stats = e_step(model, points, s.pose, options.threads, s.outlier);
    s.f = s.stats.log_likelihood + prior(s.pose);
    ++report.e_steps;
  };
  auto em_step = [&](const State& from) {  // θ ← M(E(θ)), with its E-step
    State s{from.pose, from.outlier, {}, 0};
    if (estimate_outlier) s.outlier.weight = update_outlier_weight(from.stats.outlier_N, double(points.size()));
    if (options.m_step == MStep::paper) {
      paper_m_step(model, from.stats, s.pose, options, workspace);
    } else {
      gauss_newton_m_step(model, from.stats, s.pose, options, &anchor, workspace);
    }
    evaluate(s);
    return s;
  };
  // How far one step moved the segments, in units of parameter_tolerance
  // voxels: the centre and the ends of the principal axes at 1 σ.
  const double move_unit = options.parameter_tolerance * (points.voxel_size > 0 ? points.voxel_size : 1.0);
  auto moved_less = [&](const Pose& a, const Pose& b) {
    if (!(move_unit > 0)) return false;
    for (std::size_t i = 0; i < a.components.size(); ++i) {
      const auto& p = a.components[i];
      const auto& q = b.components[i];
      if ((p.mu - q.mu).norm() >= move_unit) return false;
      const Vec3 sd = model.segments[i].lambda.cwiseSqrt();
      const Mat3 dR = q.R - p.R;
      for (int k = 0; k < 3; ++k)
        if ((q.mu - p.mu + sd[k] * dR.col(k)).norm() >= move_unit) return false;
    }
    return true;
  };

  State s;
  s.pose = pose;
  s.outlier = outlier;
  evaluate(s);
  report.objective_history.push_back(s.f);
  // One plain EM step from s; false when the fit ends (converged, non-finite).
  auto advance = [&](State& s) {
    State next = em_step(s);
    report.iterations += 1;
    if (!std::isfinite(next.f)) {  // never hand out a non-finite pose: s stays
      report.warnings.push_back("objective became non-finite; kept the last finite pose");
      return false;
    }
    const double change = next.f - s.f;
    const bool small_move = moved_less(s.pose, next.pose);
    s = std::move(next);
    report.objective_history.push_back(s.f);
    if (std::abs(change) <= options.tolerance * std::abs(s.f) || small_move) {
      report.converged = true;
      return false;
    }
    return true;
  };
  const bool squarem = options.effective_acceleration() == Acceleration::squarem;
  // The step length's cap (the R package SQUAREM's step.max): starts at 1
  // (plain EM), grows 4× whenever the cap was reached and kept, shrinks 4× when
  // a capped jump was refused.
  constexpr double kStepGrowth = 4.0;
  double step_max = 1.0;
  auto extrapolate = [&](const State& s0, const State& s2, const Eigen::VectorXd& r, const Eigen::VectorXd& v,
                         double alpha) {
    State jump;
    jump.pose = s2.pose;  // π from the last M-step
    jump.outlier = s2.outlier;
    for (int i = 0; i < model.num_segments(); ++i) {
      const Eigen::Matrix<double, 6, 1> d = -2 * alpha * r.segment<6>(6 * i) + alpha * alpha * v.segment<6>(6 * i);
      jump.pose.components[i].mu = s0.pose.components[i].mu + d.head<3>();
      jump.pose.components[i].R = s0.pose.components[i].R * so3::exp(d.tail<3>());
    }
    return jump;
  };
  const int K = model.num_segments();
  // Rotations scaled by each segment's largest standard deviation (a
  // displacement, like μ) in the SQUAREM step's norms.
  Eigen::VectorXd scale(6 * K);
  for (int i = 0; i < K; ++i) {
    scale.segment<3>(6 * i).setOnes();
    scale.segment<3>(6 * i + 3).setConstant(std::sqrt(model.segments[i].lambda.maxCoeff()));
  }
  while (report.iterations < options.max_iterations) {
    if (!squarem) {
      if (!advance(s)) break;
      continue;
    }
    const State s0 = s;
    if (!advance(s) || report.iterations >= options.max_iterations) break;
    const State s1 = s;
    if (!advance(s)) break;
    // s is θ2. The differences in the tangent space at θ0.
    Eigen::VectorXd r(6 * K), v(6 * K);
    for (int i = 0; i < K; ++i) {
      const auto& c0 = s0.pose.components[i];
      const auto& c1 = s1.pose.components[i];
      const auto& c2 = s.pose.components[i];
      const Vec3 w1 = so3::log(c0.R.transpose() * c1.R), w2 = so3::log(c0.R.transpose() * c2.R);
      r.segment<3>(6 * i) = c1.mu - c0.mu;
      v.segment<3>(6 * i) = c2.mu - 2 * c1.mu + c0.mu;
      r.segment<3>(6 * i + 3) = w1;
      v.segment<3>(6 * i + 3) = w2 - 2 * w1;
    }
    const double nr = r.cwiseProduct(scale).norm(), nv = v.cwiseProduct(scale).norm();
    if (!(nv > 0) || !(nr > 0)) continue;
    // Varadhan & Roland's SQUAREM with the step-length cap of the R package.
    const double length = std::min(step_max, nr / nv);
    const bool capped = nr / nv >= step_max;
    if (length <= 1.01) {  // θ2
      if (capped) step_max *= kStepGrowth;
      continue;
    }
    State jump = extrapolate(s0, s, r, v, -length);
    evaluate(jump);
    if (std::isfinite(jump.f)) {
      State stable = em_step(jump);  // the stabilising EM step
      report.iterations += 1;
      if (std::isfinite(stable.f) && stable.f >= s.f) {
        s = std::move(stable);
        report.objective_history.push_back(s.f);
        ++report.accelerations;
        if (capped) step_max *= kStepGrowth;
        continue;
      }
    }
    if (capped) step_max = std::max(1.0, step_max / kStepGrowth);
  }
  pose = s.pose;
  outlier = s.outlier;
  SufficientStatistics stats = std::move(s.stats);
  if (!report.converged)
    report.warnings.push_back("not converged after " + std::to_string(report.iterations) + " iterations");
  const double N = static_cast<double>(points.size());
  for (int i = 0; i < model.num_segments(); ++i) {
    if (stats.components[i].N < 1e-3 * N / model.num_segments()) {
      std::ostringstream msg;
      msg << "segment '" << model.segments[i].name << "' explains almost no points (" << stats.components[i].N << ")";
      report.warnings.push_back(msg.str());
    }
  }
  finish(stats);
  return report;
}

}  // namespace kcgmm
