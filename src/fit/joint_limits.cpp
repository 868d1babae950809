#include "fit/joint_limits.hpp"

#include <kcgmm/kinematics.hpp>
#include <kcgmm/rotation.hpp>

#include <cmath>
#include <numbers>

namespace kcgmm {

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

// The excess of every ranged angle of joint J at relative rotation R.
std::vector<double> excesses(const Joint& J, const Mat3& R) {
  const std::vector<double> a = joint_angles(J, R);
  std::vector<double> e(J.range.size(), 0.0);
  for (std::size_t k = 0; k < J.range.size() && k < a.size(); ++k) e[k] = range_excess(a[k], J.range[k][0], J.range[k][1]);
  return e;
}

}  // namespace

double range_excess(double angle, double lo, double hi) {
  if (hi - lo >= kTwoPi) return 0.0;
  // Angle relative to the range's start, in [0, 2π).
  double t = std::fmod(angle - lo, kTwoPi);
  if (t < 0) t += kTwoPi;
  const double width = hi - lo;
  if (t <= width) return 0.0;
  const double above = t - width;   // past hi
  const double below = kTwoPi - t;  // short of lo (going backwards)
  return above <= below ? above : -below;
}

double joint_limit_log_prior(const Model& model, const Pose& pose, double sigma) {
  if (!(sigma > 0)) return 0.0;
  double total = 0;
  for (const Joint& J : model.joints) {
    if (J.range.empty()) continue;
    const Mat3 R = pose.components[J.head].R.transpose() * pose.components[J.tail].R;
    for (const double e : excesses(J, R)) total -= 0.5 * (e / sigma) * (e / sigma);
  }
  return total;
}

std::vector<LimitResidual> joint_limit_residuals(const Model& model, const Pose& pose, double sigma) {
  std::vector<LimitResidual> out;
  if (!(sigma > 0)) return out;
  constexpr double h = 1e-6;
  for (int j = 0; j < model.num_joints(); ++j) {
    const Joint& J = model.joints[j];
    if (J.range.empty()) continue;
    const Mat3& Rh = pose.components[J.head].R;
    const Mat3& Rt = pose.components[J.tail].R;
    const std::vector<double> e = excesses(J, Rh.transpose() * Rt);
    bool active = false;
    for (const double v : e) active = active || v != 0.0;
    if (!active) continue;
    // Central differences: R_head exp(±h e_d) and R_tail exp(±h e_d).
    std::vector<std::array<double, 6>> d(e.size());
    for (int c = 0; c < 6; ++c) {
      Vec3 w = Vec3::Zero();
      w[c % 3] = h;
      const Mat3 plus = c < 3 ? Mat3((Rh * so3::exp(w)).transpose() * Rt) : Mat3(Rh.transpose() * Rt * so3::exp(w));
      const Mat3 minus = c < 3 ? Mat3((Rh * so3::exp(-w)).transpose() * Rt) : Mat3(Rh.transpose() * Rt * so3::exp(-w));
      const std::vector<double> ep = excesses(J, plus), em = excesses(J, minus);
      for (std::size_t k = 0; k < e.size(); ++k) {
        // Across a wrap of the angle the difference is meaningless: treat as 0.
        const double diff = ep[k] - em[k];
        d[k][c] = std::abs(diff) < 1e-2 ? diff / (2 * h) : 0.0;
      }
    }
    for (std::size_t k = 0; k < e.size(); ++k) {
      if (e[k] == 0.0) continue;
      LimitResidual r;
      r.joint = j;
      r.head = J.head;
      r.tail = J.tail;
      r.r = e[k] / sigma;
      for (int c = 0; c < 3; ++c) {
        r.J_head(c) = d[k][c] / sigma;
        r.J_tail(c) = d[k][c + 3] / sigma;
      }
      out.push_back(r);
    }
  }
  return out;
}

}  // namespace kcgmm
