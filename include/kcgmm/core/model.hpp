// The articulated body model: rigid segments (Gaussian components) and joints.
//
// A Model is the constant description of a kinematic tree, loaded once (from a
// model file, see model_file.hpp) and never changed by a fit. What a fit changes
// is a Pose (pose.hpp). This mirrors Pinocchio's Model/Data split.
//
// Segment i is a Gaussian component N(μ_i, Σ_i) with Σ_i = R_i Λ_i R_iᵀ (eq. 5).
// Λ_i is fixed: the diagonal second moments of the segment's solid shape (a
// uniformly filled cylinder, ellipsoid or box) in the segment's own frame. The
// segment's frame has its origin at the shape's centre (so μ_i is the centre).
//
// Joint j connects a head component i (the parent) and a tail component m (the
// child). Its geometry is the paper's:
//   a_ij = a_head: the joint point in the head's frame, a_ji = a_tail in the
//   tail's frame; spherical constraint (eq. 2)
//       c_s = μ_i + R_i a_ij − (μ_m + R_m a_ji),          Σ_cs = σ_s² I₃.
//   Hardy-Spicer (2 DOF, eq. 3) adds c_h = (R_i q_ij)·(R_m q_ji), Σ_ch = σ_a²;
//   q_ij ⟂ q_ji are the two rotation axes, one fixed in each segment.
//   Revolute (1 DOF, eq. 4) adds c_r = R_i q_ij − R_m q_ji, Σ_cr = σ_a² I₃.
// The head/tail order is fixed by the model file (parent first) and kept by
// every equation, as the paper requires.
//
// Rest pose: every segment's rotation is the identity; joint angles are zero.
// So in the rest pose a Hardy-Spicer joint's axes are perpendicular and a
// revolute joint's axes coincide.
#pragma once

#include <kcgmm/core/rotation.hpp>

#include <array>
#include <string>
#include <vector>

namespace kcgmm {

enum class ShapeType { cylinder, ellipsoid, box };

// A solid shape centred at the segment's origin.
// cylinder: `axis` (0=x, 1=y, 2=z) is the cylinder axis; half_extents[axis] is
//           half its length, the other two entries are the (elliptic) radii.
// ellipsoid: semi-axes. box: half side lengths.
struct Shape {
  ShapeType type = ShapeType::cylinder;
  Vec3 half_extents = Vec3::Ones();
  int axis = 2;

  // Λ: the diagonal of the uniform solid's covariance in its own frame (m²):
  // cylinder r²/4 across, L²/12 along; ellipsoid a²/5; box h²/3.
  Vec3 second_moments() const;
  // Whether a point given in the segment's frame lies inside the solid.
  bool contains(const Vec3& local) const;
  double volume() const;
  // The long axis (0, 1, 2): a cylinder's axis, else the largest half extent.
  int long_axis() const;
};

enum class JointType { spherical, hardy_spicer, revolute };

// Degrees of freedom a joint type leaves: 3, 2, 1.
int degrees_of_freedom(JointType type);
const char* to_string(JointType type);

struct Segment {
  std::string name;
  Shape shape;
  Vec3 lambda = Vec3::Ones();  // Λ_i diagonal = shape.second_moments(), m²
};

struct Joint {
  std::string name;
  JointType type = JointType::spherical;
  int head = -1;                 // i, the parent component
  int tail = -1;                 // j, the child component
  Vec3 a_head = Vec3::Zero();    // a_ij (m, head frame)
  Vec3 a_tail = Vec3::Zero();    // a_ji (m, tail frame)
  Vec3 q_head = Vec3::UnitX();   // q_ij (unit, head frame); Hardy-Spicer and revolute
  Vec3 q_tail = Vec3::UnitX();   // q_ji (unit, tail frame)
  double sigma_position = 1e-3;  // σ_s: std. dev. of each component of c_s (m)
  double sigma_axis = 0.02;      // σ_a: std. dev. of c_h or of each component of c_r
  // Range of motion of each degree of freedom (radians), in the order of
  // joint_angles() in kinematics.hpp; used by synthetic motion, not (yet) by EM.
  std::vector<std::array<double, 2>> range;
};

// A named point fixed on a segment: a fingertip, the top of the head, a wrist.
// Reported with the joints in every pose (e.g. for HumanEva's end joints).
struct Site {
  std::string name;
  int segment = -1;
  Vec3 offset = Vec3::Zero();  // in the segment's frame (m)
};

// The tree the joints form, derived from them once (Model::compute_tree) and
// read by everything that walks it: forward kinematics, the default M-step's
// block elimination, the skeletons drawn and exported, the model file's checks.
// In general a forest (a model without joints is K roots); a valid model
// (Model::validate) is one tree rooted at Model::root.
struct KinematicTree {
  std::vector<int> parent_joint;               // per segment: the joint whose tail it is; -1 for a root
  std::vector<int> parent;                     // per segment: that joint's head; -1 for a root
  std::vector<std::vector<int>> child_joints;  // per segment: the joints whose head it is, in the model's order
  // Parents before children: the roots in index order, then breadth first
  // (each segment's children in child_joints' order). Misses the segments on a
  // cycle.
  std::vector<int> segment_order;
  // The joints in segment_order's order (each segment's parent joint): every
  // head is placed before its tail. Forward kinematics walks it.
  std::vector<int> joint_order;
  // Every joint joins two different existing segments, no segment has two
  // parents, no cycle: segment_order holds every segment.
  bool forest = false;
};

struct Model {
  std::string name;
  std::vector<Segment> segments;
  std::vector<Joint> joints;
  std::vector<Site> sites;
  // Rest-pose centre of every segment (m), in the model frame: the placement the
  // joints imply with all rotations identity and the root at `rest_centers[root]`.
  std::vector<Vec3> rest_centers;
  int root = 0;  // the segment that carries the 6 free DOF (palm, torso)

  int num_segments() const { return static_cast<int>(segments.size()); }
  int num_joints() const { return static_cast<int>(joints.size()); }
  // -1 when absent.
  int segment_index(const std::string& name) const;
  int joint_index(const std::string& name) const;
  // Total degrees of freedom: 6 for the root plus each joint's.
  int degrees_of_freedom() const;
  // The joints in an order where every head comes before its tail's own joints
  // (roots first); the order forward kinematics walks: tree().joint_order.
  std::vector<int> topological_joint_order() const;
  // The tree of the joints, stored once. Throws OptionError when it is not the
  // tree of the segments and joints as they are now (compute_tree was not
  // called after they last changed): a stale tree is never used.
  const KinematicTree& tree() const;
  // Derives and stores the tree from the joints (compute_rest_centers calls it).
  // Accepts any joints (a joint naming a missing segment is left out, and the
  // tree is then not a forest); validate() says what is wrong with them.
  void compute_tree();
  // Fills the tree (compute_tree) and rest_centers: the root at `root_center`,
  // every tail at head centre + a_head − a_tail (all rest rotations are the
  // identity).
  void compute_rest_centers(const Vec3& root_center = Vec3::Zero());
  // Throws OptionError when the model is structurally inconsistent (a tree with
  // one root, unit axes, valid indices, positive sizes, the stored tree and
  // rest_centers up to date).
  void validate() const;

 private:
  KinematicTree tree_;
  // What tree_ was derived from: the number of segments and each joint's (head, tail).
  int tree_segments_ = -1;
  std::vector<std::array<int, 2>> tree_joints_;
};

// The left/right counterpart of a segment, joint or site name (left_knee <->
// right_knee), else the name itself.
std::string swap_side(const std::string& name);

}  // namespace kcgmm
