// Every constraint term of the prior, visited once: the paper's joint
// constraints (eq. 2–4, each type's interface in model/joint_constraint.hpp)
// and the soft joint range-of-motion limits (joint_limits.hpp). The prior
// (prior.cpp), both M-steps and the limits' own prior are sums over this one
// visit, so a new joint type is added in one place.
#pragma once

#include "fit/joint_limits.hpp"
#include "model/hardy_spicer_joint.hpp"
#include "model/revolute_joint.hpp"
#include "model/spherical_joint.hpp"

namespace kcgmm {

// Which terms to visit: the joint constraints when weight (w, the constraint
// weight) > 0, the active limit terms when limit_sigma > 0.
struct ConstraintWeights {
  double weight = 0;
  double limit_sigma = 0;
};

// Calls f(j, constraint) joint by joint (j its index): c_s, then c_h or c_r by
// the joint's type, then each of its limit terms outside the range. `f` is
// generic over the constraint types (each has dim, kinematic and the members of
// joint_constraint.hpp; LimitConstraint has no Euler Jacobian).
template <class F>
void for_each_constraint(const Model& model, const Pose& pose, const ConstraintWeights& weights, F&& f) {
  const double w = weights.weight;
  for (int j = 0; j < model.num_joints(); ++j) {
    const Joint& J = model.joints[j];
    const ComponentState& h = pose.components[J.head];
    const ComponentState& t = pose.components[J.tail];
    if (w > 0) {
      f(j, spherical_joint::Constraint(J, h, t, w));
      if (J.type == JointType::hardy_spicer) f(j, hardy_spicer_joint::Constraint(J, h, t, w));
      if (J.type == JointType::revolute) f(j, revolute_joint::Constraint(J, h, t, w));
    }
    if (weights.limit_sigma > 0 && !J.range.empty())
      for (const LimitConstraint& c : limit_terms(J, h.R, t.R, weights.limit_sigma)) f(j, c);
  }
}

}  // namespace kcgmm
