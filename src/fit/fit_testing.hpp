// Synthetic data for fit tests: points sampled uniformly inside each segment's
// solid at a pose (what a perfect voxel carving of the model would give).
#pragma once

#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/points.hpp>

#include <random>

namespace kcgmm::test_models {

inline PointSet sample_pose(const Model& m, const Pose& pose, int points_per_segment, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  PointSet pts;
  for (int i = 0; i < m.num_segments(); ++i) {
    const Shape& s = m.segments[i].shape;
    int n = 0;
    while (n < points_per_segment) {
      const Vec3 local = Vec3(u(rng), u(rng), u(rng)).cwiseProduct(s.half_extents);
      if (!s.contains(local)) continue;
      const Vec3 p = pose.components[i].mu + pose.components[i].R * local;
      pts.push_back(float(p.x()), float(p.y()), float(p.z()));
      ++n;
    }
  }
  return pts;
}

}  // namespace kcgmm::test_models
