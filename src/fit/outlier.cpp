#include "fit/outlier.hpp"

#include <algorithm>

namespace kcgmm {

double occupied_box_volume(const PointSet& points) {
  if (points.empty()) return 1.0;
  const auto side = [&](const std::vector<float>& v) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return std::max(double(*hi) - double(*lo) + points.voxel_size, 0.01);
  };
  return side(points.x) * side(points.y) * side(points.z);
}

double update_outlier_weight(double outlier_N, double N) {
  if (!(N > 0)) return kMinOutlierWeight;
  return std::clamp(outlier_N / N, kMinOutlierWeight, kMaxOutlierWeight);
}

}  // namespace kcgmm
