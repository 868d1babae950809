// Forward kinematics of a BVH skeleton (the conventions are in bvh.hpp).
#include <kcgmm/core/bvh.hpp>
#include <kcgmm/core/error.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace kcgmm {

namespace {

Mat3 axis_rotation(int axis, double degrees) {
  return Eigen::AngleAxisd(degrees * std::numbers::pi / 180.0, Vec3::Unit(axis)).toRotationMatrix();
}

// C = Rx(+90°): (x, y, z)_bvh → (x, −z, y), BVH's +Y up to kcgmm's +Z up.
Mat3 y_up_to_z_up() {
  Mat3 c;
  c << 1, 0, 0,  //
      0, 0, -1,  //
      0, 1, 0;
  return c;
}

BvhPose solve(const BvhClip& clip, const double* values, const BvhFkOptions& options) {
  throw_if_invalid(options.validate());
  const std::size_t n = clip.joints.size();
  BvhPose pose;
  pose.positions.resize(n);
  pose.rotations.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const BvhJoint& joint = clip.joints[j];
    Vec3 t = joint.offset;
    Mat3 r = Mat3::Identity();
    if (values) {
      for (std::size_t k = 0; k < joint.channels.size(); ++k) {
        const double v = values[joint.first_channel + k];
        const int channel = static_cast<int>(joint.channels[k]);
        if (channel < 3) {
          t[channel] = options.position_mode == BvhPositionMode::replace ? v : joint.offset[channel] + v;
        } else {
          r = r * axis_rotation(channel - 3, v);  // R = R_c1 R_c2 R_c3
        }
      }
    }
    if (joint.parent < 0) {
      pose.positions[j] = t;
      pose.rotations[j] = r;
    } else {
      const Mat3& parent_rotation = pose.rotations[joint.parent];
      pose.positions[j] = pose.positions[joint.parent] + parent_rotation * t;
      pose.rotations[j] = parent_rotation * r;
    }
  }
  const Mat3 c = options.z_up ? y_up_to_z_up() : Mat3::Identity();
  for (std::size_t j = 0; j < n; ++j) {
    pose.positions[j] = options.scale * (c * pose.positions[j]);
    pose.rotations[j] = c * pose.rotations[j];
  }
  return pose;
}

}  // namespace

std::string BvhFkOptions::validate() const {
  if (!std::isfinite(scale) || scale <= 0)
    return "BvhFkOptions.scale must be finite and positive (metres per file unit), got " + std::to_string(scale);
  return {};
}

BvhPose forward_kinematics(const BvhClip& clip, std::size_t frame, const BvhFkOptions& options) {
  if (frame >= clip.frames.size())
    throw OptionError("forward_kinematics: frame " + std::to_string(frame) + " of a clip with " +
                      std::to_string(clip.frames.size()) + " frames");
  return forward_kinematics(clip, std::span<const double>(clip.frames[frame]), options);
}

BvhPose forward_kinematics(const BvhClip& clip, std::span<const double> values, const BvhFkOptions& options) {
  if (values.size() != clip.num_channels())
    throw OptionError("forward_kinematics: " + std::to_string(values.size()) + " channel values for a skeleton with " +
                      std::to_string(clip.num_channels()) + " channels");
  return solve(clip, values.data(), options);
}

BvhPose rest_pose(const BvhClip& clip, const BvhFkOptions& options) { return solve(clip, nullptr, options); }

}  // namespace kcgmm
