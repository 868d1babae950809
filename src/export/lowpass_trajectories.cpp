// The zero-lag low-pass of a sequence's trajectories: marker positions, and
// segment centres and rotations (export_internal.hpp).
#include "export/export_internal.hpp"

#include <Eigen/SVD>

#include <cstddef>
#include <vector>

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

void lowpass_markers(MarkerTrajectories& m, const Butterworth& filter) {
  filter_each(
      m.positions.size(), m.names.size(), 3, filter,
      [&](std::size_t r, std::size_t k, int c) { return m.positions[r][k][c]; },
      [&](std::size_t r, std::size_t k, int c, double v) { m.positions[r][k][c] = v; });
}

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

}  // namespace kcgmm::exporting
