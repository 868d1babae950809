// Synthetic tracked sequences for the report and render tests and for
// tests/report/make_report_fixture.cpp: the model moved through its joint
// ranges by forward kinematics, voxelised by point-in-solid tests.
#pragma once

#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model.hpp>
#include <kcgmm/core/points.hpp>
#include <kcgmm/core/voxel_grid.hpp>

#include <algorithm>
#include <cmath>

namespace kcgmm::report::testing {

// Joint angles at frame t: every degree of freedom swings about its rest angle
// (0, or the nearer end of its range when 0 is outside it; ±20° where the
// model gives no range) through most of the room its range leaves, each with
// its own phase, a wave over the joints; the root turns about z.
inline JointAngles motion(const Model& model, int t) {
  JointAngles q = zero_angles(model);
  for (int j = 0; j < model.num_joints(); ++j)
    for (std::size_t d = 0; d < q.angles[j].size(); ++d) {
      double lo = -20 * M_PI / 180, hi = 20 * M_PI / 180;
      if (d < model.joints[j].range.size()) lo = model.joints[j].range[d][0], hi = model.joints[j].range[d][1];
      double centre = std::clamp(0.0, lo, hi), amplitude = 0.6 * std::min(hi - centre, centre - lo);
      if (amplitude < 0.1 * (hi - lo)) centre = lo + 0.25 * (hi - lo), amplitude = 0.25 * (hi - lo);
      const double phase = 0.7 * j + 1.3 * double(d);
      q.angles[j][d] = centre + amplitude * std::sin(2 * M_PI * t / 120.0 + phase);
    }
  q.root_rotation = so3::axis_angle(Vec3::UnitZ(), 0.6 * std::sin(2 * M_PI * t / 400.0));
  return q;
}

// Cells of a world-fixed lattice of edge `voxel` whose centre lies inside some
// segment's solid.
inline VoxelGrid voxelize(const Model& model, const Pose& pose, double voxel) {
  Vec3 lo = Vec3::Constant(1e9), hi = -lo;
  for (int s = 0; s < model.num_segments(); ++s) {
    const double r = model.segments[s].shape.half_extents.norm();
    lo = lo.cwiseMin(pose.components[s].mu - Vec3::Constant(r));
    hi = hi.cwiseMax(pose.components[s].mu + Vec3::Constant(r));
  }
  VoxelGrid grid;
  grid.voxel_size = voxel;
  grid.origin = (lo / voxel).array().floor().matrix() * voxel;
  for (int a = 0; a < 3; ++a) grid.dims[a] = int(std::ceil((hi[a] - grid.origin[a]) / voxel)) + 1;
  grid.occupied.assign(std::size_t(grid.dims[0]) * grid.dims[1] * grid.dims[2], 0);
  for (int s = 0; s < model.num_segments(); ++s) {
    const ComponentState& c = pose.components[s];
    const double r = model.segments[s].shape.half_extents.norm();
    int from[3], to[3];
    for (int a = 0; a < 3; ++a) {
      from[a] = std::max(0, int(std::floor((c.mu[a] - r - grid.origin[a]) / voxel)));
      to[a] = std::min(grid.dims[a] - 1, int(std::ceil((c.mu[a] + r - grid.origin[a]) / voxel)));
    }
    for (int i = from[0]; i <= to[0]; ++i)
      for (int j = from[1]; j <= to[1]; ++j)
        for (int k = from[2]; k <= to[2]; ++k) {
          const Vec3 local = c.R.transpose() * (grid.center(i, j, k) - c.mu);
          if (model.segments[s].shape.contains(local)) grid.occupied[grid.index(i, j, k)] = 1;
        }
  }
  return grid;
}

}  // namespace kcgmm::report::testing
