// Private to src/track: the body poses that look alike in a voxel hull — the
// whole body turned about the vertical (front/back) and the left/right limbs
// swapped — shared by the automatic initialisation and the recovery.
#pragma once

#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/pose.hpp>

namespace kcgmm::detail {

// The pose turned by `angle` (rad) about the vertical through the root's centre.
Pose turned_about_vertical(const Pose& pose, int root, double angle);

// The mirror image of the limbs in the root's frame (x → −x, the model's left
// is +x): every left_/right_ joint pair exchanges its relative rotations,
// mirrored, so the left arm takes the right arm's pose and vice versa; the root
// stays. Joints without a partner are mirrored in place.
Pose swapped_limbs(const Model& model, const Pose& pose);

}  // namespace kcgmm::detail
