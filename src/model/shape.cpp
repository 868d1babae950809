#include <kcgmm/core/model.hpp>

#include <cmath>

namespace kcgmm {

Vec3 Shape::second_moments() const {
  const Vec3& h = half_extents;
  switch (type) {
    case ShapeType::cylinder: {
      // Uniform solid elliptic cylinder: radius r across → r²/4; length L = 2h along → L²/12 = h²/3.
      Vec3 m = h.cwiseProduct(h) / 4.0;
      m[axis] = h[axis] * h[axis] / 3.0;
      return m;
    }
    case ShapeType::ellipsoid:
      return h.cwiseProduct(h) / 5.0;
    case ShapeType::box:
      return h.cwiseProduct(h) / 3.0;
  }
  return h;
}

int Shape::long_axis() const {
  if (type == ShapeType::cylinder) return axis;
  int a = 0;
  for (int k = 1; k < 3; ++k)
    if (half_extents[k] > half_extents[a]) a = k;
  return a;
}

bool Shape::contains(const Vec3& p) const {
  const Vec3 u = p.cwiseQuotient(half_extents);
  switch (type) {
    case ShapeType::cylinder: {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      return std::abs(u[axis]) <= 1.0 && u[a] * u[a] + u[b] * u[b] <= 1.0;
    }
    case ShapeType::ellipsoid:
      return u.squaredNorm() <= 1.0;
    case ShapeType::box:
      return u.cwiseAbs().maxCoeff() <= 1.0;
  }
  return false;
}

double Shape::volume() const {
  const Vec3& h = half_extents;
  switch (type) {
    case ShapeType::cylinder: {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      return M_PI * h[a] * h[b] * 2.0 * h[axis];
    }
    case ShapeType::ellipsoid:
      return 4.0 / 3.0 * M_PI * h.prod();
    case ShapeType::box:
      return 8.0 * h.prod();
  }
  return 0;
}

}  // namespace kcgmm
