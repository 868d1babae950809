// Fit quality without truth (quality.hpp): one blocked pass over the points,
// each point's smallest Mahalanobis distance and most likely component.
#include "fit/e_step.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/quality.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace kcgmm {

namespace {

constexpr std::size_t kBlock = 256;

// Per point: is some component within the explained distance, and which one
// (or the outlier, -1) has the highest log-density; returns the explained
// count, adds one to support[best] and, when `unexplained` is given, appends
// the indices of the points no component explains. One clone per instruction
// set, as the E-step's (e_step.cpp): the same O(N·K) loop.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) std::size_t count_explained(
    const PointSet& points, const Vec3& ref, const std::vector<ComponentTerms>& comp, float log_outlier,
    float explained_q, std::vector<double>& support, std::vector<std::size_t>* unexplained = nullptr) {
  const std::size_t N = points.size();
  const int K = static_cast<int>(comp.size());
  std::size_t explained = 0;
  alignas(64) float lx[kBlock], ly[kBlock], lz[kBlock], min_q[kBlock], best_lp[kBlock];
  alignas(64) int best[kBlock];
  const float rx = float(ref.x()), ry = float(ref.y()), rz = float(ref.z());
  for (std::size_t b0 = 0; b0 < N; b0 += kBlock) {
    const std::size_t B = std::min(kBlock, N - b0);
    for (std::size_t n = 0; n < B; ++n) {
      lx[n] = points.x[b0 + n] - rx;
      ly[n] = points.y[b0 + n] - ry;
      lz[n] = points.z[b0 + n] - rz;
      min_q[n] = std::numeric_limits<float>::infinity();
      best_lp[n] = log_outlier;
      best[n] = -1;  // the outlier (or none)
    }
    for (int i = 0; i < K; ++i) {
      const ComponentTerms& c = comp[i];
#pragma omp simd
      for (std::size_t n = 0; n < B; ++n) {
        const float dx = lx[n] - c.mx, dy = ly[n] - c.my, dz = lz[n] - c.mz;
        const float d2 = c.p00 * dx * dx + c.p11 * dy * dy + c.p22 * dz * dz +
                         2.f * (c.p01 * dx * dy + c.p02 * dx * dz + c.p12 * dy * dz);
        const float lp = c.log_norm - 0.5f * d2;
        min_q[n] = std::min(min_q[n], d2);
        const bool better = lp > best_lp[n];
        best_lp[n] = better ? lp : best_lp[n];
        best[n] = better ? i : best[n];
      }
    }
    for (std::size_t n = 0; n < B; ++n) {
      explained += min_q[n] <= explained_q;
      if (best[n] >= 0) support[best[n]] += 1;
      if (unexplained && !(min_q[n] <= explained_q)) unexplained->push_back(b0 + n);
    }
  }
  return explained;
}

}  // namespace

std::string LostRule::validate() const {
  if (!(min_explained >= 0 && min_explained <= 1)) return "min_explained must be in [0, 1]";
  if (!(min_support >= 0) || !std::isfinite(min_support)) return "min_support must be a finite number >= 0";
  if (!(max_limit_displacement >= 0) || !std::isfinite(max_limit_displacement))
    return "max_limit_displacement must be a finite number >= 0 (0: not judged)";
  if (!(min_expected_points >= 0) || !std::isfinite(min_expected_points))
    return "min_expected_points must be a finite number >= 0";
  return {};
}

LimitExcess limit_excess(const Model& model, const Pose& pose) {
  LimitExcess worst;
  const JointAngles q = joint_angles(model, pose);
  for (int j = 0; j < model.num_joints(); ++j) {
    const Joint& J = model.joints[j];
    Vec3 e = model.segments[J.tail].shape.half_extents;
    std::sort(e.data(), e.data() + 3);
    for (std::size_t d = 0; d < J.range.size() && d < q.angles[j].size(); ++d) {
      const double a = q.angles[j][d];
      const double over = std::max({0.0, J.range[d][0] - a, a - J.range[d][1]});
      const bool twist = J.type == JointType::spherical && d == 2;
      // How far the segment's far end moves: a limb hangs from its end (anchor
      // L/2 + half length L/2 = L); the pelvis hangs from near its centre.
      const double reach = J.a_tail.norm() + e[2];
      const double displacement = over * (twist ? e[1] : reach);
      if (over > 0 && displacement > worst.displacement) worst = {j, static_cast<int>(d), over, displacement};
    }
  }
  return worst;
}

void judge_lost(const Model& model, FitQuality& q, const LostRule& rule) {
  q.lost = false;
  q.lost_reason.clear();
  std::ostringstream why;
  if (q.explained < rule.min_explained) {
    why << "explained " << q.explained << " < " << rule.min_explained;
  } else if (rule.max_limit_displacement > 0 && q.limit.joint >= 0 &&
             q.limit.displacement > rule.max_limit_displacement) {
    const auto names = angle_names(model, q.limit.joint);
    why << "joint '" << model.joints[q.limit.joint].name << "' "
        << (q.limit.dof < static_cast<int>(names.size()) ? names[q.limit.dof] : "angle") << " "
        << q.limit.angle * 180 / EIGEN_PI << " deg beyond its range (" << q.limit.displacement
        << " m at the segment's end > " << rule.max_limit_displacement << ")";
  } else {
    double worst = std::numeric_limits<double>::infinity();
    int worst_segment = -1;
    for (std::size_t i = 0; i < q.support.size(); ++i) {
      const SegmentSupport& s = q.support[i];
      if (s.expected < rule.min_expected_points) continue;
      const double ratio = s.points / s.expected;
      if (ratio < worst) {
        worst = ratio;
        worst_segment = static_cast<int>(i);
      }
    }
    if (worst_segment >= 0 && worst < rule.min_support)
      why << "segment '" << model.segments[worst_segment].name << "' holds " << q.support[worst_segment].points
          << " points, " << worst << " of the " << q.support[worst_segment].expected << " expected (< "
          << rule.min_support << ")";
  }
  q.lost_reason = why.str();
  q.lost = !q.lost_reason.empty();
}

std::vector<std::size_t> unexplained_points(const Model& model, const PointSet& points, const Pose& pose) {
  std::vector<std::size_t> out;
  if (points.empty()) return out;
  const Vec3 ref(points.x[0], points.y[0], points.z[0]);
  std::vector<double> support(model.num_segments(), 0.0);
  count_explained(points, ref, component_terms(model, pose, ref, 0.0), -std::numeric_limits<float>::infinity(),
                  float(kExplainedMahalanobis * kExplainedMahalanobis), support, &out);
  return out;
}

FitQuality fit_quality(const Model& model, const PointSet& points, const Pose& pose, const EmReport& report,
                       const LostRule& rule) {
  if (const std::string why = rule.validate(); !why.empty()) throw OptionError("lost rule: " + why);
  const int K = model.num_segments();
  FitQuality q;
  q.support.resize(K);
  q.has_outlier = report.outlier_weight > 0;
  q.outlier_share = report.outlier_share;
  const std::size_t N = points.size();
  if (N == 0) {
    q.lost = true;
    q.lost_reason = "empty frame";
    return q;
  }
  q.log_likelihood_per_point = report.log_likelihood / double(N);

  const Vec3 ref(points.x[0], points.y[0], points.z[0]);
  const double log_inlier = q.has_outlier ? std::log1p(-report.outlier_weight) : 0.0;
  const float log_outlier = q.has_outlier && report.outlier_volume > 0
                                ? float(std::log(report.outlier_weight) - std::log(report.outlier_volume))
                                : -std::numeric_limits<float>::infinity();
  const std::vector<ComponentTerms> comp = component_terms(model, pose, ref, log_inlier);
  double total_volume = 0;
  for (int i = 0; i < K; ++i) total_volume += model.segments[i].shape.volume();

  std::vector<double> support(K, 0.0);
  const std::size_t explained =
      count_explained(points, ref, comp, log_outlier, float(kExplainedMahalanobis * kExplainedMahalanobis), support);
  q.explained = double(explained) / double(N);
  const double voxel = points.voxel_size;
  for (int i = 0; i < K; ++i) {
    const double volume = model.segments[i].shape.volume();
    q.support[i].points = support[i];
    q.support[i].expected =
        voxel > 0 ? volume / (voxel * voxel * voxel) : (total_volume > 0 ? double(N) * volume / total_volume : 0.0);
  }
  q.limit = limit_excess(model, pose);
  judge_lost(model, q, rule);
  return q;
}

}  // namespace kcgmm
