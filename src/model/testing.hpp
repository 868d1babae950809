// Small models built in code for tests (not part of the public API).
#pragma once

#include <kcgmm/core/model.hpp>

namespace kcgmm::test_models {

// A chain of four cylinders along +z joined by one joint of each type:
// base —spherical— a —hardy_spicer— b —revolute— c, plus a tip site on c.
inline Model chain_model(double sigma_position = 1e-3, double sigma_axis = 0.02) {
  Model m;
  m.name = "chain";
  auto cylinder = [](const std::string& name, double length, double rx, double ry) {
    Segment s;
    s.name = name;
    s.shape.type = ShapeType::cylinder;
    s.shape.axis = 2;
    s.shape.half_extents = Vec3(rx, ry, length / 2);
    s.lambda = s.shape.second_moments();
    return s;
  };
  m.segments = {cylinder("base", 0.10, 0.04, 0.025), cylinder("a", 0.08, 0.015, 0.012),
                cylinder("b", 0.06, 0.012, 0.010), cylinder("c", 0.05, 0.010, 0.008)};
  auto joint = [&](const std::string& name, JointType type, int head, int tail) {
    Joint j;
    j.name = name;
    j.type = type;
    j.head = head;
    j.tail = tail;
    j.a_head = Vec3(0, 0, m.segments[head].shape.half_extents.z());
    j.a_tail = Vec3(0, 0, -m.segments[tail].shape.half_extents.z());
    j.sigma_position = sigma_position;
    j.sigma_axis = sigma_axis;
    return j;
  };
  m.joints.push_back(joint("j0", JointType::spherical, 0, 1));
  Joint hs = joint("j1", JointType::hardy_spicer, 1, 2);
  hs.q_head = Vec3::UnitX();
  hs.q_tail = Vec3::UnitY();
  m.joints.push_back(hs);
  Joint rv = joint("j2", JointType::revolute, 2, 3);
  rv.q_head = rv.q_tail = Vec3::UnitX();
  m.joints.push_back(rv);
  m.sites.push_back({"tip", 3, Vec3(0, 0, 0.025)});
  m.root = 0;
  m.compute_rest_centers(Vec3(0.1, -0.2, 0.3));
  m.validate();
  return m;
}

}  // namespace kcgmm::test_models
