// Shared by the exporters (private).
#pragma once

#include <kcgmm/export.hpp>

namespace kcgmm::exporting {

// C = Rx(+90°): the map from BVH/glTF's Y-up axes to kcgmm's Z-up world,
// (x, y, z) → (x, −z, y) (bvh.hpp). Files are written in Cᵀ; identity without y_up.
Mat3 y_up_to_world(bool y_up);

// BVH and glTF without a known rate: 60 Hz.
inline constexpr double kDefaultFrameRate = 60.0;
inline double frame_rate_or_default(const ExportOptions& options) {
  return options.frame_rate > 0 ? options.frame_rate : kDefaultFrameRate;
}

}  // namespace kcgmm::exporting
