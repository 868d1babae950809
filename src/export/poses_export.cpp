// The poses format: a poses file back as kcgmm.pose/1 records, low-passed when
// asked (export.hpp, "poses").
#include "export/export_internal.hpp"

#include <kcgmm/core/model.hpp>

#include <Eigen/SVD>

#include <cstddef>
#include <optional>
#include <ostream>

namespace kcgmm::exporting {

namespace {

// Every sampled coordinate of `rows` (row, item) through the zero-lag filter;
// gaps (NaN) stay gaps.
template <typename Get, typename Set>
void filter_each(std::size_t rows, std::size_t items, int coordinates, const Butterworth& filter, Get get, Set set) {
  std::vector<double> x(rows);
  for (std::size_t k = 0; k < items; ++k)
    for (int c = 0; c < coordinates; ++c) {
      for (std::size_t row = 0; row < rows; ++row) x[row] = get(row, k, c);
      const std::vector<double> y = filtfilt_runs(filter, x);
      for (std::size_t row = 0; row < rows; ++row) set(row, k, c, y[row]);
    }
}

// The rotation nearest (Frobenius) to M.
Mat3 nearest_rotation(const Mat3& M) {
  const Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace

void lowpass_segments(MarkerTrajectories& m, const Butterworth& filter) {
  const std::size_t rows = m.segment_centers.size();
  filter_each(
      rows, m.segments.size(), 3, filter,
      [&](std::size_t r, std::size_t k, int c) { return m.segment_centers[r][k][c]; },
      [&](std::size_t r, std::size_t k, int c, double v) { m.segment_centers[r][k][c] = v; });
  filter_each(
      rows, m.segments.size(), 9, filter,
      [&](std::size_t r, std::size_t k, int c) { return m.segment_rotations[r][k](c / 3, c % 3); },
      [&](std::size_t r, std::size_t k, int c, double v) { m.segment_rotations[r][k](c / 3, c % 3) = v; });
  for (std::vector<Mat3>& row : m.segment_rotations)
    for (Mat3& R : row)
      if (R.allFinite()) R = nearest_rotation(R);
}

void write_poses_text(std::ostream& out, const PoseSequence& sequence, const Timeline& timeline,
                      const std::optional<Butterworth>& filter, const std::string& description) {
  // The records' own joints (a user's convention included), the segments' poses.
  MarkerTrajectories m = marker_trajectories(sequence, timeline);
  if (filter) {
    filter_each(
        timeline.rows(), m.names.size(), 3, *filter,
        [&](std::size_t r, std::size_t k, int c) { return m.positions[r][k][c]; },
        [&](std::size_t r, std::size_t k, int c, double v) { m.positions[r][k][c] = v; });
    lowpass_segments(m, *filter);
  }
  // A file filtered before says so first: "A; then B".
  const auto described = [&](const std::string& before) {
    return before.empty() ? description : before + "; then " + description;
  };
  // The pose the next empty frame carries: the last written record's.
  std::optional<PoseRecord> last;
  for (std::size_t i = 0; i < sequence.records.size(); ++i) {
    PoseRecord r = sequence.records[i];
    const std::size_t row = static_cast<std::size_t>(r.frame - timeline.first_frame);
    r.time = timeline.time(row);
    const bool measured = timeline.record[row] == static_cast<int>(i);
    if (measured && filter) {
      for (std::size_t k = 0; k < m.names.size(); ++k) r.joints[m.names[k]] = m.positions[row][k];
      for (std::size_t k = 0; k < m.segments.size(); ++k)
        r.segments[m.segments[k]] = SegmentRecord{m.segment_centers[row][k], m.segment_rotations[row][k]};
      r.filter = described(r.filter);
    } else if (!measured && filter && last) {
      // An empty frame carries the pose before it: now the filtered one.
      r.joints = last->joints;
      r.segments = last->segments;
      r.filter = last->filter;
    }
    out << to_json_line(r) << '\n';
    if (measured || last) last = std::move(r);
  }
}

}  // namespace kcgmm::exporting
