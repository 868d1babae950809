#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model.hpp>

#include <cmath>
#include <set>

namespace kcgmm {

int degrees_of_freedom(JointType type) {
  switch (type) {
    case JointType::spherical:
      return 3;
    case JointType::hardy_spicer:
      return 2;
    case JointType::revolute:
      return 1;
  }
  return 0;
}

const char* to_string(JointType type) {
  switch (type) {
    case JointType::spherical:
      return "spherical";
    case JointType::hardy_spicer:
      return "hardy_spicer";
    case JointType::revolute:
      return "revolute";
  }
  return "?";
}

int Model::segment_index(const std::string& n) const {
  for (int i = 0; i < num_segments(); ++i)
    if (segments[i].name == n) return i;
  return -1;
}

std::string swap_side(const std::string& name) {
  if (name.rfind("left_", 0) == 0) return "right_" + name.substr(5);
  if (name.rfind("right_", 0) == 0) return "left_" + name.substr(6);
  return name;
}

int Model::joint_index(const std::string& n) const {
  for (int i = 0; i < num_joints(); ++i)
    if (joints[i].name == n) return i;
  return -1;
}

int Model::degrees_of_freedom() const {
  int dof = 6;
  for (const auto& j : joints) dof += kcgmm::degrees_of_freedom(j.type);
  return dof;
}

std::vector<int> Model::topological_joint_order() const { return tree().joint_order; }

void Model::compute_rest_centers(const Vec3& root_center) {
  compute_tree();
  rest_centers.assign(segments.size(), Vec3::Zero());
  if (root >= 0 && root < num_segments()) rest_centers[root] = root_center;
  for (int j : tree_.joint_order) {  // only joints between existing segments
    const Joint& J = joints[j];
    rest_centers[J.tail] = rest_centers[J.head] + J.a_head - J.a_tail;
  }
}

void Model::validate() const {
  auto fail = [&](const std::string& why) { throw OptionError("model '" + name + "': " + why); };
  if (segments.empty()) fail("no segments");
  if (root < 0 || root >= num_segments()) fail("root index out of range");
  if (rest_centers.size() != segments.size()) fail("rest_centers does not match the segments");
  std::set<std::string> names;
  for (const auto& s : segments) {
    if (!names.insert(s.name).second) fail("duplicate segment '" + s.name + "'");
    if (!(s.shape.half_extents.array() > 0).all() || !s.shape.half_extents.allFinite())
      fail("segment '" + s.name + "' has a non-positive size");
    if (s.shape.axis < 0 || s.shape.axis > 2) fail("segment '" + s.name + "' has a bad axis");
    if (!(s.lambda.array() > 0).all()) fail("segment '" + s.name + "' has a non-positive Λ");
  }
  std::vector<int> parents(segments.size(), 0);
  for (const auto& j : joints) {
    const std::string where = "joint '" + j.name + "'";
    if (j.head < 0 || j.head >= num_segments() || j.tail < 0 || j.tail >= num_segments())
      fail(where + " refers to a missing segment");
    if (j.head == j.tail) fail(where + " joins a segment to itself");
    if (j.tail == root) fail(where + " makes the root a child");
    if (++parents[j.tail] > 1) fail("segment '" + segments[j.tail].name + "' has two parents");
    if (!(j.sigma_position > 0) || !(j.sigma_axis > 0)) fail(where + " needs positive sigmas");
    if (j.type != JointType::spherical) {
      if (std::abs(j.q_head.norm() - 1) > 1e-6 || std::abs(j.q_tail.norm() - 1) > 1e-6)
        fail(where + " axes must be unit vectors");
      if (j.type == JointType::hardy_spicer && std::abs(j.q_head.dot(j.q_tail)) > 1e-6)
        fail(where + " Hardy-Spicer axes must be perpendicular");
      if (j.type == JointType::revolute && (j.q_head - j.q_tail).norm() > 1e-6)
        fail(where + " revolute axes must coincide in the rest pose");
    }
    if (!j.range.empty() && static_cast<int>(j.range.size()) != kcgmm::degrees_of_freedom(j.type))
      fail(where + " range needs one [lo, hi] per degree of freedom");
  }
  if (tree().joint_order.size() != joints.size() || static_cast<int>(joints.size()) != num_segments() - 1)
    fail("joints must form one tree over all segments, rooted at '" + segments[root].name + "'");
  for (const auto& s : sites)
    if (s.segment < 0 || s.segment >= num_segments()) fail("site '" + s.name + "' refers to a missing segment");
}

}  // namespace kcgmm
