// The poses-file record of a tracked frame (track.hpp): the io layer's pose
// record (poses.hpp) plus what tracking measured. Lives in track so that the
// poses format (io) knows nothing of FrameResult.
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/track.hpp>

#include <algorithm>

namespace kcgmm {

PoseRecord make_record(const Model& model, const FrameResult& result, long frame, const JointConvention& convention) {
  PoseRecord r = make_record(model, result.pose, frame);
  apply_joint_convention(model, result.pose, convention, r.joints);
  const EmReport& report = result.report;
  r.iterations = report.iterations;
  r.converged = report.converged;
  r.objective = report.objective;
  r.seconds = report.seconds;
  const std::size_t n = std::min(report.residuals.size(), model.joints.size());
  for (std::size_t j = 0; j < n; ++j) r.residuals[model.joints[j].name] = report.residuals[j];
  r.warnings = report.warnings;
  r.empty = result.empty;
  r.recovered = result.recovered;
  r.searched = result.searched;
  r.recovery = result.recovery;
  r.points = long(result.num_points);
  r.source = result.name;
  const FitQuality& fq = result.quality;
  QualityRecord q;
  q.explained = fq.explained;
  q.log_likelihood_per_point = fq.log_likelihood_per_point;
  if (fq.has_outlier) {
    q.outlier_weight = report.outlier_weight;
    q.outlier_share = fq.outlier_share;
  }
  const std::size_t k = std::min(fq.support.size(), model.segments.size());
  for (std::size_t i = 0; i < k; ++i) q.support[model.segments[i].name] = fq.support[i];
  if (fq.limit.joint >= 0 && fq.limit.joint < model.num_joints()) {
    q.limit_joint = model.joints[fq.limit.joint].name;
    const auto names = angle_names(model, fq.limit.joint);
    q.limit_angle = fq.limit.dof < static_cast<int>(names.size()) ? names[fq.limit.dof] : "";
    q.limit_excess_deg = fq.limit.angle * 180 / EIGEN_PI;
    q.limit_displacement = fq.limit.displacement;
  }
  q.lost = fq.lost;
  q.lost_reason = fq.lost_reason;
  r.quality = std::move(q);
  return r;
}

}  // namespace kcgmm
