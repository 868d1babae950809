// The projection of camera.hpp in the form the carver evaluates millions of
// times (private). One point rule, used by Camera::project/sees, by the
// per-voxel reference carver and by the octree's leaves, so that they agree to
// the last bit; and its interval twin, which bounds that rule over a box.
//
// The interval functions mirror the point expressions operation by operation.
// Rounding to nearest is monotone, so each interval computed in floating point
// contains the floating-point value the point expression gives for any input
// inside the input intervals: the bounds are conservative for the computed
// values, not only for the exact ones.
#pragma once

#include <kcgmm/carve/camera.hpp>

#include <algorithm>
#include <cmath>

namespace kcgmm::carve_detail {

struct Interval {
  double lo, hi;
};

inline Interval operator+(Interval a, Interval b) { return {a.lo + b.lo, a.hi + b.hi}; }
inline Interval operator+(Interval a, double b) { return {a.lo + b, a.hi + b}; }
inline Interval operator*(double s, Interval a) {
  return s >= 0 ? Interval{s * a.lo, s * a.hi} : Interval{s * a.hi, s * a.lo};
}
// a·s with the scalar on the right: s·a, since products commute exactly.
inline Interval operator*(Interval a, double s) { return s * a; }
inline Interval operator*(Interval a, Interval b) {
  const double p0 = a.lo * b.lo, p1 = a.lo * b.hi, p2 = a.hi * b.lo, p3 = a.hi * b.hi;
  return {std::min(std::min(p0, p1), std::min(p2, p3)), std::max(std::max(p0, p1), std::max(p2, p3))};
}
// a·a: tighter than a*a when a straddles 0; contains the computed x*x for x in a.
inline Interval square(Interval a) {
  const double l = a.lo * a.lo, h = a.hi * a.hi;
  if (a.lo >= 0) return {l, h};
  if (a.hi <= 0) return {h, l};
  return {0.0, std::max(l, h)};
}

// The constants of one camera, laid out for the inner loops.
struct CameraConstants {
  double r[9] = {}, t[3] = {};
  double fx = 1, fy = 1, cx = 0, cy = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  double max_radius2 = 0;
  bool distorted = false;
  int width = 0, height = 0;

  CameraConstants() = default;
  // `with_radius`: also find max_radius2 (a root search; only pixel_of needs it).
  explicit CameraConstants(const Camera& camera, bool with_radius = true) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) r[3 * i + j] = camera.R(i, j);
      t[i] = camera.t[i];
    }
    fx = camera.fx();
    fy = camera.fy();
    cx = camera.cx();
    cy = camera.cy();
    k1 = camera.dist[0];
    k2 = camera.dist[1];
    p1 = camera.dist[2];
    p2 = camera.dist[3];
    k3 = camera.dist[4];
    distorted = camera.distorted();
    max_radius2 = with_radius ? camera.max_radius2() : 0.0;
    width = camera.width;
    height = camera.height;
  }
};

inline void to_camera(const CameraConstants& c, double X, double Y, double Z, double& xc, double& yc, double& zc) {
  xc = c.r[0] * X + c.r[1] * Y + c.r[2] * Z + c.t[0];
  yc = c.r[3] * X + c.r[4] * Y + c.r[5] * Z + c.t[1];
  zc = c.r[6] * X + c.r[7] * Y + c.r[8] * Z + c.t[2];
}

// Distortion of camera.hpp, written as its interval twin below.
inline void distort(const CameraConstants& c, double x, double y, double& xd, double& yd) {
  if (!c.distorted) {
    xd = x;
    yd = y;
    return;
  }
  const double x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
  const double radial = 1.0 + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3));
  xd = x * radial + 2.0 * c.p1 * xy + c.p2 * (r2 + 2.0 * x2);
  yd = y * radial + c.p1 * (r2 + 2.0 * y2) + 2.0 * c.p2 * xy;
}

inline void distort(const CameraConstants& c, Interval x, Interval y, Interval& xd, Interval& yd) {
  if (!c.distorted) {
    xd = x;
    yd = y;
    return;
  }
  const Interval x2 = square(x), y2 = square(y), xy = x * y, r2 = x2 + y2;
  const Interval radial = r2 * (r2 * (r2 * c.k3 + c.k2) + c.k1) + 1.0;
  xd = x * radial + (2.0 * c.p1) * xy + c.p2 * (r2 + 2.0 * x2);
  yd = y * radial + c.p1 * (r2 + 2.0 * y2) + (2.0 * c.p2) * xy;
}

// The pixel a camera sees a world point in (camera.hpp's rule); false when not
// seen. The pixel index is ⌊u + ½⌋ computed in double, compared before the
// conversion to int so that huge or NaN positions are simply "not seen".
inline bool pixel_of(const CameraConstants& c, double X, double Y, double Z, double near, int& col, int& row) {
  double xc, yc, zc;
  to_camera(c, X, Y, Z, xc, yc, zc);
  if (!(zc > near)) return false;
  const double x = xc / zc, y = yc / zc;
  if (c.distorted && !(x * x + y * y < c.max_radius2)) return false;
  double xd, yd;
  distort(c, x, y, xd, yd);
  const double fu = std::floor(c.fx * xd + c.cx + 0.5), fv = std::floor(c.fy * yd + c.cy + 0.5);
  if (!(fu >= 0 && fu < c.width && fv >= 0 && fv < c.height)) return false;
  col = static_cast<int>(fu);
  row = static_cast<int>(fv);
  return true;
}

}  // namespace kcgmm::carve_detail
