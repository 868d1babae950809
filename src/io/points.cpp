// PointSet checks shared by every reader and by fit().
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/points.hpp>

#include <cmath>
#include <sstream>

namespace kcgmm {

void check_finite(const PointSet& points) {
  if (points.y.size() != points.x.size() || points.z.size() != points.x.size()) {
    std::ostringstream reason;
    reason << "point coordinates have different lengths (x " << points.x.size() << ", y " << points.y.size() << ", z "
           << points.z.size() << ")";
    throw InputError(points.source, reason.str());
  }
  for (std::size_t n = 0; n < points.size(); ++n) {
    if (!std::isfinite(points.x[n]) || !std::isfinite(points.y[n]) || !std::isfinite(points.z[n])) {
      std::ostringstream reason;
      reason << "point " << n << " is not finite (" << points.x[n] << ", " << points.y[n] << ", " << points.z[n] << ")";
      throw InputError(points.source, reason.str());
    }
  }
}

}  // namespace kcgmm
