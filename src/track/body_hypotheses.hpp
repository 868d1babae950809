// Private to src/track: the body poses that look alike in a voxel hull — the
// whole body turned about the vertical (front/back) and the left/right limbs
// swapped — shared by the automatic initialisation and the recovery.
#pragma once

#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/pose.hpp>

#include <vector>

namespace kcgmm::detail {

// The pose turned by `angle` (rad) about the vertical through the root's centre.
Pose turned_about_vertical(const Pose& pose, int root, double angle);

// The mirror image of the limbs in the root's frame (x → −x, the model's left
// is +x): every left_/right_ joint pair exchanges its relative rotations,
// mirrored, so the left arm takes the right arm's pose and vice versa; the root
// stays. Joints without a partner are mirrored in place.
Pose swapped_limbs(const Model& model, const Pose& pose);

// The joints whose tail's twist about its own long axis is seen only through a
// child hinged to it (a revolute or Hardy-Spicer joint below: a shoulder above
// an elbow, a hip above a knee): the segment is symmetric about that axis, so
// a limb can settle with its hinge bending the wrong way.
std::vector<int> twistable_joints(const Model& model);
// The joints below `joint`'s tail that are hinges (revolute or Hardy-Spicer:
// the elbow below a shoulder), and the segments they hinge to it.
std::vector<int> hinges_below(const Model& model, int joint);
std::vector<int> hinged_below(const Model& model, int joint);

// The pose with joint `joint`'s tail, and everything below it, turned by
// `angle` (rad) about the tail's long axis (from the joint to the tail's
// centre) through the joint.
Pose twisted_limb(const Model& model, const Pose& pose, int joint, double angle);

// The pose with joint `joint`'s tail, and everything below it, turned about the
// joint by the smallest rotation that points the line from the joint to the
// farthest of those segments' centres at `target`.
Pose aimed_limb(const Model& model, const Pose& pose, int joint, const Vec3& target);
// The pose with joint `joint`'s angles clamped into their ranges (the tail,
// and everything below it, turned about the joint to match): a limb bent far
// beyond its range of motion brought back to the nearest end of it.
Pose joint_into_range(const Model& model, const Pose& pose, int joint);
// `pose` with hinge `joint` (revolute) straightened: its angle at 0 clamped into
// its range, the segments below it following rigidly.
Pose hinge_straightened(const Model& model, const Pose& pose, int joint);
// Joint `joint`'s tail and every segment below it.
std::vector<int> segments_below(const Model& model, int joint);

}  // namespace kcgmm::detail
