// EM for one frame (sec. 3): E-step (eq. 9) → M-step → until the penalised
// log-likelihood F (eq. 6/8) changes by less than tolerance·|F|.
#include "fit/e_step.hpp"
#include "fit/joint_limits.hpp"
#include "fit/m_steps.hpp"
#include "fit/outlier.hpp"
#include "fit/prior.hpp"

#include <kcgmm/error.hpp>
#include <kcgmm/fit.hpp>

#include <chrono>
#include <cmath>
#include <sstream>

namespace kcgmm {

const char* to_string(MStep m) { return m == MStep::paper ? "paper" : "default"; }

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
  if (!(joint_limit_sigma >= 0) || !std::isfinite(joint_limit_sigma)) return "joint_limit_sigma must be a finite number >= 0";
  if (!(temporal_sigma >= 0) || !std::isfinite(temporal_sigma)) return "temporal_sigma must be a finite number >= 0";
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
  const auto start = std::chrono::steady_clock::now();
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("EM options: " + why);
  if (pose.components.size() != model.segments.size())
    throw OptionError("pose has " + std::to_string(pose.components.size()) + " components, model '" + model.name +
                      "' has " + std::to_string(model.segments.size()));
  check_finite(points);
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

  SufficientStatistics stats = e_step(model, points, pose, options.threads, outlier);
  double f = stats.log_likelihood + prior(pose);
  report.objective_history.push_back(f);
  for (int it = 1; it <= options.max_iterations; ++it) {
    const Pose previous = pose;
    const OutlierComponent previous_outlier = outlier;
    if (estimate_outlier) outlier.weight = update_outlier_weight(stats.outlier_N, double(points.size()));
    if (options.m_step == MStep::paper) {
      paper_m_step(model, stats, pose, options);
    } else {
      gauss_newton_m_step(model, stats, pose, options, &anchor);
    }
    SufficientStatistics next = e_step(model, points, pose, options.threads, outlier);
    const double f_next = next.log_likelihood + prior(pose);
    report.iterations = it;
    if (!std::isfinite(f_next)) {
      pose = previous;  // never hand out a non-finite pose
      outlier = previous_outlier;
      report.warnings.push_back("objective became non-finite; kept the last finite pose");
      break;
    }
    stats = std::move(next);
    report.objective_history.push_back(f_next);
    const double change = f_next - f;
    f = f_next;
    if (std::abs(change) <= options.tolerance * std::abs(f)) {
      report.converged = true;
      break;
    }
  }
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
