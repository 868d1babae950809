// Shared by the exporters (private).
#pragma once

#include "export/lowpass.hpp"

#include <kcgmm/export/export.hpp>

#include <optional>
#include <ostream>
#include <string>

namespace kcgmm::exporting {

// C = Rx(+90°): the map from BVH/glTF's Y-up axes to kcgmm's Z-up world,
// (x, y, z) → (x, −z, y) (bvh.hpp). Files are written in Cᵀ; identity without y_up.
Mat3 y_up_to_world(bool y_up);

// BVH and glTF without a known rate: 60 Hz.
inline constexpr double kDefaultFrameRate = 60.0;
inline double frame_rate_or_default(const ExportOptions& options) {
  return options.frame_rate > 0 ? options.frame_rate : kDefaultFrameRate;
}

// The BVH/glTF skeleton in a pose (skeleton.cpp, conventions in export.hpp):
// joint k's frame F_k = R_segment · restᵀ (model axes); the rotation its
// channels hold (F_root for the root, F_parentᵀ F_k otherwise); the root's
// point μ + R·anchor; the OFFSET as written, rest(parent)·offset (0 for the root).
Mat3 bvh_frame(const BvhExportJoint& joint, const Pose& pose);
Mat3 bvh_local_rotation(const std::vector<BvhExportJoint>& skeleton, std::size_t k, const Pose& pose);
Vec3 bvh_root_position(const BvhExportJoint& root, const Pose& pose);
Vec3 bvh_rest_offset(const std::vector<BvhExportJoint>& skeleton, std::size_t k);

// Every marker coordinate through the zero-lag filter (lowpass.hpp); gaps stay
// (lowpass_trajectories.cpp).
void lowpass_markers(MarkerTrajectories& m, const Butterworth& filter);
// Every segment's centre and rotation through the zero-lag filter, each
// rotation then taken to the nearest rotation (export.hpp, "poses"); gaps stay.
void lowpass_segments(MarkerTrajectories& m, const Butterworth& filter);

// The poses format (export.hpp, "poses"): the records on `timeline`, their
// joints and segments low-passed by `filter` when given (`description` goes
// into each filtered record's "filter"), written line by line to `out`.
void write_poses_text(std::ostream& out, const PoseSequence& sequence, const Timeline& timeline,
                      const std::optional<Butterworth>& filter, const std::string& description);

}  // namespace kcgmm::exporting
