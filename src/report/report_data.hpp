// The numbers behind the report page, before they are encoded into it.
//
// Everything here is index-aligned with the estimate records sorted by frame
// number ("frame index" f). Per-frame errors use evaluate()'s definitions:
// joint error ‖t_j − e_j‖; relative joint error ‖(t_j − t_r) − (e_j − e_r)‖ for
// the reference joint r (r itself left out); centre error ‖t_s − e_s‖; angle
// error the geodesic angle of R_tᵀ R_e in degrees. A value that does not exist
// (no truth for the frame, a name missing on one side, a frame not evaluated)
// is NaN.
#pragma once

#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/model.hpp>
#include <kcgmm/core/poses.hpp>

#include <optional>
#include <string>
#include <vector>

namespace kcgmm::report {

// A histogram with evaluate()'s mode bins (eval.hpp, histogram_mode): bin k is
// [min + k·width, min + (k+1)·width), the maximum in the last bin, so the centre
// of the tallest bin is the mode that evaluate() reports.
struct Histogram {
  double min = 0;
  double width = 0;
  std::vector<std::size_t> counts;
};
// Throws kcgmm::Error for an empty sample.
Histogram mode_histogram(const std::vector<double>& values);

// The viewer's points: the model's joints, then its sites.
std::vector<std::string> point_names(const Model& model);

// Skeleton edges over nodes 0..P−1 (point_names) and P..P+K−1 (segment
// centres): each segment's parent joint is joined to the segment's other
// joints and sites; the root's centre is joined to all of its joints and sites.
std::vector<std::pair<int, int>> skeleton_edges(const Model& model);

struct FrameErrors {
  // Per frame index.
  std::vector<float> joint_mean, relative_mean, center_mean, angle_mean;
  // Per frame index × point (point_names order), m.
  std::vector<float> joint;
  // Samples behind the histograms: every common name in every evaluated frame,
  // as evaluate() pools them.
  std::vector<double> joint_sample, relative_sample, center_sample, angle_sample;
};

// `estimate` sorted by frame; `truth_for` the truth record of each frame index
// (nullptr for none); only frames evaluate() evaluated are filled.
FrameErrors frame_errors(const Model& model, const std::vector<PoseRecord>& estimate,
                         const std::vector<const PoseRecord*>& truth_for, const EvalReport& evaluation);

// Geodesic angle between two rotations (degrees).
double rotation_angle_deg(const Mat3& a, const Mat3& b);

}  // namespace kcgmm::report
